/* MD units to physical ones for the report (report_units.c). */
#ifndef AN_REPORT_UNITS_H
#define AN_REPORT_UNITS_H

/* The scene's [drum] gravity (MODEL.md's 5 if absent). */
double rp_scene_gravity(const char *scene_text);
/* The MD time unit in seconds for a length unit of length_mm mm. */
double rp_time_unit_s(double length_mm, double gravity_md);

#endif
