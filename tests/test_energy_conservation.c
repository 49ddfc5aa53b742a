/* With damping and friction off (gamma_n = gamma_s = 0, k_g = 0, mu = 0)
 * the model is conservative: particles bouncing under gravity in a rotating
 * drum (whose smooth wall then does no work) keep their total energy, and the
 * engine's dissipation and wall-work accumulators stay exactly zero. */
#include "advance.h"
#include "check.h"
#include "energy.h"
#include "scene_fixture.h"

int main(void)
{
    double dt = 0.001;
    tb_scene sc = fixture_scene(12.0, 10.0, 0.2, 5.0, dt);
    sc.gamma_n = 0.0;
    sc.kg = 0.0;
    fixture_friction(&sc, 0.0, 0.0);
    tb_sim s;
    int64_t n = 0;
    /* a loose 4 x 4 x 6 block of particles, some velocity each */
    fixture_sim(&s, &sc, 96, 1.0);
    for (int ix = 0; ix < 4; ix++)
        for (int iy = 0; iy < 4; iy++)
            for (int iz = 0; iz < 6; iz++) {
                s.pos[n] = (tb_vec3){-2.4 + 1.6 * ix, -2.4 + 1.6 * iy, 1.5 + 1.8 * iz};
                s.vel[n] = (tb_vec3){0.3 * ((n * 7) % 5 - 2), 0.2 * ((n * 3) % 7 - 3), 0.25 * ((n % 3) - 1)};
                n++;
            }
    CHECK(fixture_start(&s) == 0, "prepare");
    CHECK(!s.has_transverse && !s.has_history, "transverse terms must be off");

    tb_energy e0 = tb_energy_compute(&s);
    double E0 = e0.kinetic + e0.rotational + e0.potential + e0.elastic;
    tb_advance_report rep;
    tb_error err;
    tb_advance_opts opts = tb_advance_to(40000);
    CHECK(tb_advance(&s, &opts, &rep, &err) == 0, "advance: %s", err.msg);
    tb_energy e1 = tb_energy_compute(&s);
    double E1 = e1.kinetic + e1.rotational + e1.potential + e1.elastic;
    double scale = tb_energy_scale(&s);
    printf("E0 %.9g E1 %.9g drift %.3e of N m g D, residual %.3e, max overlap %.4f\n", E0, E1,
           (E1 - E0) / scale, rep.residual, rep.max_overlap);
    CHECK(fabs(E1 - E0) < 2e-4 * scale, "energy drift %.3e of the scale", (E1 - E0) / scale);
    CHECK(rep.dissipated == 0.0, "dissipated %.3g with no damping", rep.dissipated);
    CHECK(rep.work_wall == 0.0, "a smooth wall did work %.3g", rep.work_wall);
    CHECK(rep.max_overlap > 0.0, "the particles must actually collide");
    CHECK(e1.rotational == 0.0, "no friction, so no spin");
    tb_sim_free(&s);
    return check_report("test_energy_conservation");
}
