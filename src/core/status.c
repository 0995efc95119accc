/*
 * Status names and the per-thread error message. The message lives in thread-local
 * storage, like errno: each thread that enters the library sees only its own.
 */
#include "core.h"

#include <stdarg.h>
#include <stdio.h>
#include <string.h>

enum { MESSAGE_CAPACITY = 1024 };

static _Thread_local char last_message[MESSAGE_CAPACITY];

int geob_version_number(void)
{
    return GEOB_VERSION_NUMBER;
}

const char *geob_version_string(void)
{
#define GEOB_STR2(x) #x
#define GEOB_STR(x) GEOB_STR2(x)
    return GEOB_STR(GEOB_VERSION_MAJOR) "." GEOB_STR(GEOB_VERSION_MINOR) "." GEOB_STR(
        GEOB_VERSION_PATCH);
#undef GEOB_STR
#undef GEOB_STR2
}

const char *geob_strerror(geob_status status)
{
    switch (status) {
    case GEOB_OK: return "GEOB_OK: success";
    case GEOB_EINVAL: return "GEOB_EINVAL: invalid argument";
    case GEOB_ENOMEM: return "GEOB_ENOMEM: out of memory";
    case GEOB_EIO: return "GEOB_EIO: input/output error";
    case GEOB_EPARSE: return "GEOB_EPARSE: malformed input";
    case GEOB_EMESH: return "GEOB_EMESH: mesh not usable for this stage";
    case GEOB_ECANCELED: return "GEOB_ECANCELED: canceled";
    case GEOB_ELIMIT: return "GEOB_ELIMIT: over the memory limit";
    case GEOB_ECORRUPT: return "GEOB_ECORRUPT: damaged or foreign file";
    case GEOB_EMISMATCH: return "GEOB_EMISMATCH: inputs do not match";
    }
    return "unknown geobound status";
}

const char *geob_errmsg(void)
{
    return last_message;
}

geob_status geob_fail(geob_status status, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    geob_vsnprintf_c(last_message, sizeof last_message, fmt, ap);
    va_end(ap);
    return status;
}

geob_status geob_fail_prefix(geob_status status, const char *fmt, ...)
{
    char prefix[MESSAGE_CAPACITY];
    char old[MESSAGE_CAPACITY];
    va_list ap;
    va_start(ap, fmt);
    geob_vsnprintf_c(prefix, sizeof prefix, fmt, ap);
    va_end(ap);
    memcpy(old, last_message, sizeof old);
    size_t n = strlen(prefix);
    memcpy(last_message, prefix, n + 1);
    strncat(last_message, old, sizeof last_message - n - 1);
    return status;
}
