/*
 * Numbers in the command's text output, each rounded to the side it must be on: a bound
 * printed to the nearest decimal can land on the wrong side of the value it bounds (10
 * digits to the nearest: 8,771 of the 154,822 printed intervals of the evaluation cases
 * excluded the truth that the computed interval held, by up to 5e-10 relative), so a
 * lower bound is printed as a decimal <= it, an upper bound as a decimal >= it, and
 * other numbers to the nearest: with 17 significant digits, which read back (strtod) as
 * the same double, bit for bit.
 * The command never sets a locale, so '.' is the decimal point here as everywhere in it.
 *
 * Method, for p significant digits (1..17) and a finite x != 0:
 *  1. d = printf("%.*e", p - 1, x), a p-digit decimal. Conversions of up to DECIMAL_DIG
 *     (>= 17) digits are correctly rounded (C11 F.5; glibc's are exact at any length), in
 *     whatever rounding mode: d = x where a p-digit decimal holds x exactly, and otherwise
 *     d is one of the two p-digit decimals g_lo < x < g_hi around x.
 *  2. back = strtold(d) is correctly rounded too, so monotonic, and x is a long double
 *     exactly: d >= x would give back >= x, so back < x proves d < x; likewise back > x
 *     proves d > x. (A 64-bit long double leaves the side open only for a d within about
 *     5e-20 relative of x; a plain double would leave it open at 17 digits always.)
 *  3. back == x leaves the side open, unless d = x: d is a double exactly
 *     (decimal_is_double, an integer test) and back == x, strtold returning a decimal
 *     that is a double as that double.
 *  4. A d on the wrong side, or on an unknown side, steps one unit of its last digit
 *     outward (step_magnitude). Not exact, x lies strictly between g_lo and g_hi and d is
 *     one of them, so the step down gives a decimal <= g_lo < x, the step up one >= g_hi > x.
 * So a lower bound prints as x itself where p digits hold x, otherwise as g_lo (step 2,
 * or step 4 from g_hi) or, where step 3 left the side open, as g_lo or one unit below
 * it: always within two units of its last digit below x (2e-16 relative at 17 digits);
 * an upper bound likewise above x.
 * Subnormals take the same path (printf and strtold are exact for them too); a step down
 * never reaches 0 (the first digit is at least 1, and 1 followed by zeros steps to nines
 * one place lower); a step up from near DBL_MAX may read back as inf, still >= x. Zeros
 * and infinities are exact: printed as they are, in every rounding.
 * Cost: one printf and, for a bound, one strtold and a few dozen integer steps.
 */
#include "cli.h"

#include <assert.h>
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

/* A decimal as %e writes it: sign, n digits d.ddd (the first one non-zero unless the
 * number is 0) times 10^exp. */
typedef struct decimal {
    bool neg;
    int n;
    char dig[CLI_ROUND_TRIP_DIGITS];
    int exp;
} decimal;

static void read_decimal(const char *e, int digits, decimal *d)
{
    d->neg = *e == '-';
    if (d->neg)
        e++;
    d->n = digits;
    d->dig[0] = *e++;
    if (*e == '.')
        e++;
    for (int k = 1; k < digits; k++)
        d->dig[k] = *e++;
    assert(*e == 'e');
    d->exp = (int)strtol(e + 1, NULL, 10);
}

/* Whether the decimal is a double exactly: its digits m (< 10^17) times 10^q, q = exp -
 * (n - 1), are m 2^q 5^q, a double when 5^-q divides m (q < 0) and the odd part of
 * m 5^q is below 2^53. Such a decimal lies between 1e-24 (5^25 > 10^17) and 1e39
 * (5^23 > 2^53), inside the doubles' normal range. */
static bool decimal_is_double(const decimal *d)
{
    uint64_t m = 0;
    for (int k = 0; k < d->n; k++)
        m = 10 * m + (uint64_t)(d->dig[k] - '0');
    if (m == 0)
        return true;
    while (m % 2 == 0)
        m /= 2;
    const uint64_t odd_limit = UINT64_C(1) << 53;
    for (int q = d->exp - (d->n - 1); q != 0; q += q < 0 ? 1 : -1) {
        if (q < 0 && m % 5)
            return false;
        if (q > 0 && m > (odd_limit - 1) / 5)
            return false;
        m = q < 0 ? m / 5 : m * 5;
    }
    return m < odd_limit;
}

/* One unit of the last digit away from zero, or toward it; 10...0 toward zero becomes
 * 9...9 one place lower (the largest p-digit decimal below it), 9...9 away from zero
 * 10...0 one place higher. */
static void step_magnitude(decimal *d, bool away)
{
    int k = d->n - 1;
    if (away) {
        for (; k >= 0 && d->dig[k] == '9'; k--)
            d->dig[k] = '0';
        if (k >= 0) {
            d->dig[k]++;
        } else {
            d->dig[0] = '1';
            d->exp++;
        }
        return;
    }
    for (; d->dig[k] == '0'; k--)
        d->dig[k] = '9';
    assert(k >= 0); /* the first digit is not 0 */
    d->dig[k]--;
    if (d->dig[0] == '0') {
        memmove(d->dig, d->dig + 1, (size_t)(d->n - 1));
        d->dig[d->n - 1] = '9';
        d->exp--;
    }
}

/* As printf's %.*g with `digits`: style e for an exponent below -4 or at least digits,
 * otherwise f; trailing zeros dropped, and the point with them. */
static void put_decimal(char *text, const decimal *d, int digits)
{
    int n = d->n;
    while (n > 1 && d->dig[n - 1] == '0')
        n--;
    char *s = text;
    if (d->neg)
        *s++ = '-';
    int exponent = d->exp;
    if (exponent < -4 || exponent >= digits) {
        *s++ = d->dig[0];
        if (n > 1) {
            *s++ = '.';
            memcpy(s, d->dig + 1, (size_t)(n - 1));
            s += n - 1;
        }
        snprintf(s, CLI_NUMBER_SIZE - (size_t)(s - text), "e%c%02d", exponent < 0 ? '-' : '+',
                 abs(exponent));
        return;
    }
    if (exponent < 0) {
        *s++ = '0';
        *s++ = '.';
        for (int k = 0; k < -exponent - 1; k++)
            *s++ = '0';
        memcpy(s, d->dig, (size_t)n);
        s += n;
    } else {
        for (int k = 0; k <= exponent; k++) /* exponent < digits: dropped zeros are in dig */
            *s++ = d->dig[k];
        if (n > exponent + 1) {
            *s++ = '.';
            memcpy(s, d->dig + exponent + 1, (size_t)(n - exponent - 1));
            s += n - exponent - 1;
        }
    }
    *s = '\0';
}

const char *cli_number(char *text, double x, int digits, cli_rounding rounding)
{
    assert(digits >= 1 && digits <= CLI_ROUND_TRIP_DIGITS);
    if (isinf(x) || isnan(x)) {
        snprintf(text, CLI_NUMBER_SIZE, "%s", isnan(x) ? "nan" : x > 0 ? "inf" : "-inf");
        return text;
    }
    if (rounding == CLI_NEAREST || x == 0) {
        snprintf(text, CLI_NUMBER_SIZE, "%.*g", digits, x);
        return text;
    }
    char e[CLI_NUMBER_SIZE];
    snprintf(e, sizeof e, "%.*e", digits - 1, x);
    decimal d;
    read_decimal(e, digits, &d);
    /* a lower bound below zero, or an upper one above, may grow in magnitude; the others
     * must not */
    bool away = (rounding == CLI_UP) == (x > 0);
    long double back = strtold(e, NULL);
    bool on_its_side = away ? fabsl(back) > fabsl(x) : fabsl(back) < fabsl(x);
    if (!on_its_side && !(back == x && decimal_is_double(&d)))
        step_magnitude(&d, away);
    put_decimal(text, &d, digits);
    return text;
}
