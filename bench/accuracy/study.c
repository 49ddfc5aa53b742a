#include "study.h"

#include <arkode/arkode_erkstep.h>
#include <math.h>
#include <string.h>
#include <time.h>

#include "verlet.h"

const int study_tables[] = {ARKODE_BOGACKI_SHAMPINE_4_2_3, ARKODE_DORMAND_PRINCE_7_4_5,
                            ARKODE_VERNER_8_5_6, ARKODE_FEHLBERG_13_7_8};
const char *const study_table_names[] = {"BS3(2)", "DP5(4)", "Verner6(5)", "Fehlberg8(7)"};
const int study_ntables = 4;

static const double fractions[] = {5, 7, 10, 14, 20, 30, 50, 70, 100, 140, 200};

int study_methods(study_method *out, int max, int with_arkode)
{
    int n = 0;
    for (int v = 0; v < 2; v++)
        for (size_t k = 0; k < sizeof fractions / sizeof *fractions && n < max; k++) {
            study_method *m = &out[n++];
            memset(m, 0, sizeof *m);
            m->kind = v ? M_VERLET_PRED : M_VERLET_HALF;
            m->fraction = fractions[k];
            snprintf(m->label, sizeof m->label, "%s", v ? "verlet-pred" : "verlet-half");
        }
    /* with_arkode: 1 every pair, 2 only the default pair, 0 none */
    for (int t = 0; with_arkode && t < study_ntables; t++) {
        if (with_arkode == 2 && study_tables[t] != ARKODE_DORMAND_PRINCE_7_4_5) continue;
        for (int e = 3; e <= 10 && n < max; e++) {
            study_method *m = &out[n++];
            memset(m, 0, sizeof *m);
            m->kind = M_ARKODE;
            m->rtol = pow(10.0, -e);
            m->table = study_tables[t];
            snprintf(m->label, sizeof m->label, "arkode-%s", study_table_names[t]);
        }
    }
    return n;
}

double study_cpu(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

int study_start(tb_sim *s, const study_method *m, int fresh, tb_arkode **ark, tb_error *err)
{
    *ark = NULL;
    s->scene.damping_predicted = m->kind == M_VERLET_PRED;
    int rc = tb_verlet_prepare(s, err);
    if (rc) return rc;
    if (m->kind != M_ARKODE) {
        if (fresh) tb_verlet_initial_forces(s);
        return TB_OK;
    }
    tb_arkode_opts o = {m->rtol, 1e-3 * m->rtol, m->table};
    return tb_arkode_create(ark, s, &o, err);
}

int study_step(tb_sim *s, tb_arkode *ark, tb_error *err)
{
    return ark ? tb_arkode_step(ark, s, err) : tb_verlet_step(s, err);
}

tb_scene study_scene(double length, double diameter, double omega, double g, double dt)
{
    tb_scene sc;
    memset(&sc, 0, sizeof sc);
    strcpy(sc.path, "study");
    sc.length = length;
    sc.diameter = diameter;
    sc.omega = omega;
    sc.gravity = g;
    sc.wall_rough = 1;
    sc.kn = 1000.0;
    sc.gamma_n = 5.0;
    sc.kg = 500.0;
    sc.history_reset = 0.1;
    sc.nspecies = 1;
    strcpy(sc.species[0].name, "b");
    /* the big species' friction: the strongest transverse coupling */
    sc.species[0].diameter = 2.0 * pow(2.0, 1.0 / 6.0);
    sc.species[0].gamma_s = 10.0;
    sc.species[0].mu = 0.5;
    sc.species[0].volume_share = 1.0;
    sc.gamma_s_pair[0][0] = 10.0;
    sc.mu_pair[0][0] = 0.5;
    sc.dt = dt;
    sc.revolutions = 1;
    return sc;
}
