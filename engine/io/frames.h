/* The recorded frames of a run (docs/output.md, "Exporting a frame"): which
 * steps have one, found in RUNDIR/output/run.h5 and, past what run.h5 maps
 * (an index not yet rebuilt, or missing), in the segment files themselves;
 * and one frame read back as particles. Read-only: never writes the run. */
#ifndef TB_FRAMES_H
#define TB_FRAMES_H

#include <stddef.h>
#include <stdint.h>

#include "sim.h"

/* Where one frame is: a file of the run output and its row there. */
typedef struct tb_frame_ref {
    int64_t step;
    double time;
    int64_t row;        /* in position/value */
    int64_t vel_row;    /* in velocity/value, or -1 (not recorded at this step) */
    int file;           /* index into tb_frame_list.path */
} tb_frame_ref;

typedef struct tb_frame_list {
    int64_t n;
    tb_frame_ref *f;    /* in increasing step order */
    int nfiles;
    char (*path)[TB_PATH_MAX + 64];
    double dt;          /* the run's dt (root attribute of the files) */
    char index_path[TB_PATH_MAX + 64];   /* RUNDIR/output/run.h5 */
    int index_ok;       /* run.h5 was read */
    int nsegments_read; /* segment files whose frames run.h5 does not map */
} tb_frame_list;

/* One frame as particles, in particle index order. vel and omega are NULL
 * when not recorded (frames never hold omega; a checkpoint does). */
typedef struct tb_frame {
    int64_t n;
    int64_t step;
    double time, dt;
    int32_t *id, *species;
    double *diameter;
    tb_vec3 *pos, *vel, *omega;
    char source[TB_PATH_MAX + 64];   /* the file it was read from */
} tb_frame;

/* Lists the frames of the run in rundir. A run with no frame gives n = 0
 * (not an error); an unreadable run.h5 is passed over for the segments. */
int tb_frames_list(const char *rundir, tb_frame_list *fl, tb_error *err);
void tb_frames_list_free(tb_frame_list *fl);

/* The index of the frame at `step`, or -1. */
int64_t tb_frames_find(const tb_frame_list *fl, int64_t step);

/* Reads frame k of fl for the run's scene sc: positions, velocities where
 * recorded, species, diameters, ids; refuses a frame that is not whole
 * (a missing segment reads as NaN through run.h5) or whose species are not
 * the scene's, naming the file and the step. */
int tb_frame_read(const tb_frame_list *fl, int64_t k, const tb_scene *sc, tb_frame *fr, tb_error *err);

/* A frame of the whole state s (a checkpoint): positions, velocities and
 * angular velocities at full precision. Copies. */
int tb_frame_from_sim(const tb_sim *s, const char *source, tb_frame *fr, tb_error *err);

void tb_frame_free(tb_frame *fr);

#endif
