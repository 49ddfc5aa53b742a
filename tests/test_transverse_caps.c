/* Eq. 2's two terms are each bounded by mu |f_n|; the bound never alters
 * the history u. */
#include "check.h"
#include "contact.h"

int main(void)
{
    tb_contact_params cp = {1000.0, 5.0, 500.0, 0.01, 0.002, 0};
    tb_vec3 n = {0.0, 1.0, 0.0};
    double delta = 0.01, mu = 0.3, gs = 6.0;
    double fn = cp.kn * delta;   /* vn = 0 */

    /* fast sliding, no history: the damping term sits at the bound */
    tb_vec3 w = {5.0, 0.0, 0.0};
    tb_contact_result r = tb_contact_eval(&cp, gs, mu, n, delta, 0.0, w, w, NULL, 1);
    CHECK_REL(sqrt(v3_dot(r.ft, r.ft)), mu * fn, 1e-12);
    CHECK(r.ft.x < 0.0, "friction opposes sliding");
    CHECK_ABS(r.f.y, fn, 1e-12);

    /* slow sliding: below the bound, exactly -gamma_s v^s */
    tb_vec3 wslow = {0.1, 0.0, 0.2};
    r = tb_contact_eval(&cp, gs, mu, n, delta, 0.0, wslow, wslow, NULL, 1);
    CHECK_ABS(r.ft.x, -gs * 0.1, 1e-15);
    CHECK_ABS(r.ft.z, -gs * 0.2, 1e-15);

    /* a large history: the spring term sits at the bound, u is untouched */
    tb_vec3 u = {0.05, 0.0, 0.0};
    tb_vec3 wzero = {0.0, 0.0, 0.0};
    r = tb_contact_eval(&cp, gs, mu, n, delta, 0.0, wzero, wzero, &u, 1);
    CHECK(u.x == 0.05 && u.y == 0.0 && u.z == 0.0, "the cap must not modify u");
    CHECK_REL(sqrt(v3_dot(r.ft, r.ft)), mu * fn, 1e-12);   /* k_g u = 25 > 3 */

    /* both at the bound and parallel: the total reaches 2 mu |f_n| */
    u = (tb_vec3){0.05, 0.0, 0.0};
    r = tb_contact_eval(&cp, gs, mu, n, delta, 0.0, w, w, &u, 1);
    CHECK_REL(sqrt(v3_dot(r.ft, r.ft)), 2.0 * mu * fn, 1e-12);
    CHECK_ABS(u.x, 0.05 + 5.0 * cp.dt, 1e-15);

    /* the bound uses |f_n| of the unclamped Eq. 1: a separating contact whose
     * damping makes f_n attractive still bounds by its magnitude */
    double vn = 3.0;   /* separating fast: k_n delta - gamma_n vn = 10 - 15 = -5 */
    r = tb_contact_eval(&cp, gs, mu, n, delta, vn, w, w, NULL, 1);
    CHECK_ABS(r.f.y - r.ft.y, -5.0, 1e-12);
    CHECK_REL(sqrt(v3_dot(r.ft, r.ft)), mu * 5.0, 1e-12);

    /* mu = 0: no transverse force at all */
    r = tb_contact_eval(&cp, gs, 0.0, n, delta, 0.0, w, w, NULL, 1);
    CHECK(r.ft.x == 0.0 && r.ft.z == 0.0, "mu = 0 leaves a transverse force");
    return check_report("test_transverse_caps");
}
