/* The zstd filter as an HDF5 dynamic plugin (libh5zstd_tumbler.so), for
 * readers of our files outside the engine: h5py, h5dump, other codes. Put
 * its folder on HDF5_PLUGIN_PATH. Debian 12's python3-hdf5plugin ships none
 * of its compiled filters and no Debian package provides zstd for HDF5, so
 * without it h5py cannot decode a chunk. */
#include <H5PLextern.h>

#include "h5zstd.h"

H5PL_type_t H5PLget_plugin_type(void)
{
    return H5PL_TYPE_FILTER;
}

const void *H5PLget_plugin_info(void)
{
    return tb_h5zstd_class();
}
