/*
 * Numbers in text read and written the same under every locale. A program that calls
 * setlocale(LC_ALL, "de_DE.UTF-8") (Qt and GTK programs do) makes strtod stop at the
 * '.' of "1.5" and printf write "1,5"; the mesh readers, the PLY writer and every
 * message use these calls instead, so files stay interchangeable and messages alike.
 *
 * The "C" locale object is made once (pthread_once) and kept for the life of the
 * process: a read-only object, like the process's own "C" locale. Each call switches
 * only the calling thread to it with uselocale() and back, so neither other threads
 * nor the program's own locale see a change. If the object cannot be made (no memory)
 * the calls run in the caller's locale, as plain strtod and vsnprintf would.
 * Cost: two uselocale() calls (a thread-local pointer swap each) per call.
 */
#include "core.h"

#include <locale.h>
#include <pthread.h>
#include <stdarg.h>
#include <stdlib.h>

static pthread_once_t c_locale_once = PTHREAD_ONCE_INIT;
static locale_t c_locale = (locale_t)0;

static void c_locale_make(void)
{
    c_locale = newlocale(LC_ALL_MASK, "C", (locale_t)0);
}

/* The thread's locale before switching to "C", or (locale_t)0 if nothing switched. */
static locale_t c_locale_enter(void)
{
    pthread_once(&c_locale_once, c_locale_make);
    return c_locale ? uselocale(c_locale) : (locale_t)0;
}

static void c_locale_leave(locale_t previous)
{
    if (previous)
        uselocale(previous);
}

double geob_strtod_c(const char *s, char **end)
{
    locale_t previous = c_locale_enter();
    double v = strtod(s, end);
    c_locale_leave(previous);
    return v;
}

int geob_vsnprintf_c(char *buf, size_t size, const char *fmt, va_list ap)
{
    locale_t previous = c_locale_enter();
    int n = vsnprintf(buf, size, fmt, ap);
    c_locale_leave(previous);
    return n;
}

int geob_snprintf_c(char *buf, size_t size, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    int n = geob_vsnprintf_c(buf, size, fmt, ap);
    va_end(ap);
    return n;
}
