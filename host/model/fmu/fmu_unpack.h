/*
 * fmu_unpack.h -- an FMU archive (a zip file, untrusted) unpacked into a
 * private cache folder keyed by the SHA-256 of the file:
 *
 *     $XDG_CACHE_HOME/mmd/fmu/<sha256>/   (else ~/.cache/mmd/fmu/<sha256>/)
 *
 * The folders are created 0700 and must belong to the user.  An archive is
 * unpacked into a temporary folder beside the final one and renamed into
 * place only when every entry was written, so a cache folder is always
 * complete; an archive already in the cache is not unpacked again.
 *
 * Refused, before anything is written: more than MMD_FMU_MAX_ENTRIES
 * entries, or files and folders (the folders names imply count, each
 * once), a declared total size above MMD_FMU_MAX_BYTES, entry names
 * deeper than MMD_FMU_MAX_DEPTH or longer than MMD_FMU_MAX_NAME, names that
 * are absolute, contain "..", ".", empty components, backslashes, control
 * characters or a drive letter, symbolic links and other special files.
 * While writing: an entry that inflates beyond its declared size, a CRC
 * error, two entries of the same name.  A refused archive's
 * temporary folder is removed; one left by a process that was killed
 * meanwhile is removed by the next unpack that finds no other unpacking
 * under way (each holds a shared lock on the cache's .unpack.lock).  Files are created with
 * openat(O_CREAT | O_EXCL | O_NOFOLLOW) below the folder's own descriptor,
 * so no name can lead outside it.
 */
#ifndef MMD_FMU_UNPACK_H
#define MMD_FMU_UNPACK_H

#include <stddef.h>

/* Vehicle-model FMUs with their tire, road and table resources measure a
 * few MB to some tens of MB unpacked; 256 MiB leaves room for the largest
 * and bounds the disk a hostile archive (a "zip bomb") can take. */
#define MMD_FMU_MAX_BYTES (256ull << 20)
/* A generated FMU holds tens of files (sources, binaries, resources);
 * 10,000 bounds the work of one with millions of empty entries. */
#define MMD_FMU_MAX_ENTRIES 10000
/* Folders count as entries, the ones an entry's name implies as well as
 * the ones listed: files and folders together are at most
 * MMD_FMU_MAX_ENTRIES.  A name has at most MMD_FMU_MAX_DEPTH components
 * and MMD_FMU_MAX_NAME bytes (an FMU's deepest is some five levels:
 * resources/tires/front/left.tir), so every path below the cache folder
 * is short and a few hundred entries cannot make 200,000 folders. */
#define MMD_FMU_MAX_DEPTH 32
#define MMD_FMU_MAX_NAME 1024

/* Unpack `fmu` (a file name) and write the unpacked folder into dir.
 * Returns 0, or -1 with a reason (without the file name, which the caller
 * adds) in err. */
int mmd_fmu_unpack(const char *fmu, char *dir, size_t dirlen, char *err,
                   size_t errlen);

/* The cache folder FMUs are unpacked into (created if missing). */
int mmd_fmu_cache_dir(char *dir, size_t dirlen, char *err, size_t errlen);

#endif
