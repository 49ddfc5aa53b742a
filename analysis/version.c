/* tumbler-analyze --version: this build (the project version and the git
 * commit at build time, cmake/build_info.cmake) and the libraries it runs
 * with, as loaded. */
#include <hdf5.h>
#include <jansson.h>
#include <plplot.h>
#include <png.h>
#include <stdio.h>
#include <zstd.h>

#include "tb_build_info.h"

int an_version_main(void);

int an_version_main(void)
{
    unsigned maj, min, rel;
    H5get_libversion(&maj, &min, &rel);
    char plplot[80] = "?";
    plgver(plplot);
    printf("tumbler-analyze %s (git %s)\n", TB_BUILD_VERSION, TB_BUILD_COMMIT);
    printf("HDF5 %u.%u.%u, zstd %s, PLplot %s, libpng %s, jansson %s\n", maj, min, rel, ZSTD_versionString(),
           plplot, png_get_libpng_ver(NULL), jansson_version_str());
    return 0;
}
