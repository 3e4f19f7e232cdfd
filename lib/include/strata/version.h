/* strata's version, for C and C++ (included by strata.h and strata_c.h). The top-level
 * CMakeLists.txt reads the project version from here: change it here only. */
#ifndef STRATA_VERSION_H
#define STRATA_VERSION_H

#define STRATA_VERSION_MAJOR 0
#define STRATA_VERSION_MINOR 1
#define STRATA_VERSION_PATCH 0
/* One number that compares in order: 10000 * major + 100 * minor + patch. */
#define STRATA_VERSION (STRATA_VERSION_MAJOR * 10000 + STRATA_VERSION_MINOR * 100 + STRATA_VERSION_PATCH)

#endif /* STRATA_VERSION_H */
