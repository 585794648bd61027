/* FMU states in a loop, for valgrind and for RSS: get, serialize, deserialize, set and
   free, ITERATIONS times, stepping between. Exits with 1 if the resident set grows by more
   than MAX_GROWTH_KB between the first tenth of the loop and its end.

   state_loop SO GUID ITERATIONS MAX_GROWTH_KB */
#include <unistd.h>

#include "fmu.h"

static long rss_kb(void) {
    long pages_total, pages_resident;
    FILE *f = fopen("/proc/self/statm", "r");
    if (!f || fscanf(f, "%ld %ld", &pages_total, &pages_resident) != 2) exit(2);
    fclose(f);
    return pages_resident * (sysconf(_SC_PAGESIZE) / 1024);
}

int main(int argc, char **argv) {
    if (argc != 5) {
        fprintf(stderr, "usage: state_loop SO GUID ITERATIONS MAX_GROWTH_KB\n");
        return 2;
    }
    Fmu f = fmu_load(argv[1]);
    long n = atol(argv[3]), max_growth = atol(argv[4]);
    fmi2Component c = fmu_start(&f, "states", argv[2]);
    const double h = 1e-3;
    double t = 0.0;
    long rss_warm = 0;
    size_t size = 0;
    for (long k = 0; k < n; k++) {
        if (k == n / 10) rss_warm = rss_kb();
        fmi2FMUstate s = NULL, r = NULL;
        FMU_CHECK(f.do_step(c, t, h, 1));
        t += h;
        FMU_CHECK(f.get_state(c, &s));
        FMU_CHECK(f.get_state(c, &s)); /* update in place: no new allocation kept */
        FMU_CHECK(f.state_size(c, s, &size));
        fmi2Byte *bytes = malloc(size);
        FMU_CHECK(f.serialize(c, s, bytes, size));
        FMU_CHECK(f.deserialize(c, bytes, size, &r));
        free(bytes);
        FMU_CHECK(f.set_state(c, r));
        FMU_CHECK(f.free_state(c, &s));
        FMU_CHECK(f.free_state(c, &r));
        if (s || r) {
            fprintf(stderr, "fmi2FreeFMUstate left a pointer set\n");
            return 1;
        }
    }
    long rss_end = rss_kb();
    fmi2FMUstate left = NULL;
    FMU_CHECK(f.get_state(c, &left)); /* freed by fmi2FreeInstance */
    f.free_instance(c);
    dlclose(f.so);
    printf("state loop: %ld iterations, %zu-byte states, RSS %ld kB -> %ld kB\n", n, size,
           rss_warm, rss_end);
    if (rss_end - rss_warm > max_growth) {
        fprintf(stderr, "RSS grew by %ld kB (> %ld kB)\n", rss_end - rss_warm, max_growth);
        return 1;
    }
    return 0;
}
