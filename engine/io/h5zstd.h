/* The zstd HDF5 filter under its registered id 32015, registered
 * in-process, so that h5py with hdf5plugin reads our files. cd_values:
 * [0] the level; from dataset creation (set_local) also [1] 0x54425a31
 * ("TBZ1") and [2] the chunk's byte size at the filter's stage, which a
 * decompressed frame must match (docs/output.md). */
#ifndef TB_H5ZSTD_H
#define TB_H5ZSTD_H

#define TB_H5Z_FILTER_ZSTD 32015

/* Registers the filter once; returns 0 or a negative value. */
int tb_h5zstd_register(void);

/* The filter's H5Z_class2_t, for the dynamic plugin (h5zstd_plugin.c) that
 * lets h5py and other HDF5 readers decode our files. */
const void *tb_h5zstd_class(void);

#endif
