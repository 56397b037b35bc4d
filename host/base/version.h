/*
 * version.h -- the version of this build of mmd: `git describe --always
 * --dirty` of the checkout it was built from, else the VERSION file (the
 * Makefile writes it into the build's gen/version.c).
 */
#ifndef MMD_VERSION_H
#define MMD_VERSION_H

/* "e22aad2", "e22aad2-dirty", or VERSION's line ("0.1.0"). */
const char *mmd_version(void);

#endif
