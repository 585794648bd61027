/* The controller and plant FMUs in closed loop, for valgrind: every controller output
   wired to the plant input of the same name and back (the wiring, by value reference, is
   read from the model descriptions by `cargo xtask valgrind`), a sine angle demand.

   closed_loop CTRL_SO CTRL_GUID PLANT_SO PLANT_GUID SECONDS C2P P2C DEMAND
   C2P, P2C: "from_vr:to_vr,..."; DEMAND: "vr:vr" (shoulder and elbow angle demand). */
#include <math.h>

#include "fmu.h"

#define MAXW 16

int main(int argc, char **argv) {
    if (argc != 9) {
        fprintf(stderr, "usage: closed_loop CTRL_SO CTRL_GUID PLANT_SO PLANT_GUID SECONDS C2P P2C DEMAND\n");
        return 2;
    }
    Fmu ctl = fmu_load(argv[1]), pl = fmu_load(argv[3]);
    double seconds = atof(argv[5]);
    fmi2ValueReference c_out[MAXW], p_in[MAXW], p_out[MAXW], c_in[MAXW], dem[2], dem2[2];
    size_t n_c2p = fmu_pairs(argv[6], c_out, p_in, MAXW);
    size_t n_p2c = fmu_pairs(argv[7], p_out, c_in, MAXW);
    if (n_c2p == 0 || n_p2c == 0 || fmu_pairs(argv[8], dem, dem2, 1) != 1) {
        fprintf(stderr, "bad wiring arguments\n");
        return 2;
    }
    fmi2Component c = fmu_start(&ctl, "controller", argv[2]);
    fmi2Component p = fmu_start(&pl, "plant", argv[4]);
    const double h = 1e-3;
    long steps = lround(seconds / h);
    double v[MAXW], peak = 0.0;
    for (long k = 0; k < steps; k++) {
        double t = k * h;
        /* Gauss-Seidel: plant angles to the controller, a 0.5 Hz sine demand, step the
           controller, its commands to the plant, step the plant. */
        FMU_CHECK(pl.get_real(p, p_out, n_p2c, v));
        FMU_CHECK(ctl.set_real(c, c_in, n_p2c, v));
        double d[2] = {0.3 * sin(M_PI * t), 1.2 + 0.3 * sin(M_PI * t + 1.0)};
        fmi2ValueReference dv[2] = {dem[0], dem2[0]};
        FMU_CHECK(ctl.set_real(c, dv, 2, d));
        FMU_CHECK(ctl.do_step(c, t, h, 1));
        FMU_CHECK(ctl.get_real(c, c_out, n_c2p, v));
        FMU_CHECK(pl.set_real(p, p_in, n_c2p, v));
        FMU_CHECK(pl.do_step(p, t, h, 1));
        FMU_CHECK(pl.get_real(p, p_out, n_p2c, v));
        for (size_t i = 0; i < n_p2c; i++) {
            if (!isfinite(v[i])) {
                fprintf(stderr, "non-finite plant output at t = %g\n", t);
                return 1;
            }
            if (fabs(v[i]) > peak) peak = fabs(v[i]);
        }
    }
    FMU_CHECK(ctl.terminate(c));
    FMU_CHECK(pl.terminate(p));
    ctl.free_instance(c);
    pl.free_instance(p);
    dlclose(ctl.so);
    dlclose(pl.so);
    printf("closed loop: %ld steps of %g s, peak |angle| %.4f rad\n", steps, h, peak);
    return 0;
}
