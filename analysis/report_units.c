/* Physical units beside the MD ones on the report's page, when the user
 * gives the length unit in mm (report --length-mm). The paper's conversion
 * (MODEL.md, "Runs in the paper"): g relates the units, g_MD L_MD / T_MD^2 =
 * 9806.65 mm/s^2, so T_MD = sqrt(g_MD L_MD / 9806.65) s, which for the
 * paper's g = 5 is the paper's "T_MD ~ 1e-2 sqrt(5 L_MD) s", and a drum at
 * omega turns at omega / (2 pi T_MD) Hz (the paper's ~7.1 omega / sqrt(L_MD)
 * Hz: 43 rpm for 4 mm at omega = 0.2). */
#include "report_units.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#define G_STANDARD_MM_S2 9806.65

/* [drum] gravity of the scene's text, MODEL.md's 5 if it has none. */
double rp_scene_gravity(const char *text)
{
    int in_drum = 0;
    for (const char *s = text; s && *s;) {
        while (*s == ' ' || *s == '\t') s++;
        if (*s == '[') in_drum = !strncmp(s, "[drum]", 6);
        else if (in_drum && !strncmp(s, "gravity", 7)) {
            const char *e = strchr(s, '='), *nl = strchr(s, '\n');
            if (e && (!nl || e < nl)) {
                double g = strtod(e + 1, NULL);
                if (g > 0 && isfinite(g)) return g;
            }
        }
        const char *nl = strchr(s, '\n');
        if (!nl) break;
        s = nl + 1;
    }
    return 5.0;
}

double rp_time_unit_s(double length_mm, double gravity_md)
{
    return sqrt(gravity_md * length_mm / G_STANDARD_MM_S2);
}
