/*
 * The numbers the geobound command prints (src/cli/numbers.c): a lower bound as a
 * decimal <= its value, an upper bound as one >= it, other numbers to the nearest, and
 * 17 digits that read back as the same double, bit for bit. Every printed decimal is
 * compared exactly with the double's exact decimal expansion, computed here in integers
 * (x = n 2^e: n 5^-e or n 2^e in base 10^9, written out digit by digit), not with printf;
 * also that a bound lies within two units of its last digit of its value, that a decimal
 * holding x exactly is printed as it is, and that the text is what %.*g would write. On
 * edge cases (zeros, infinities, powers of two and ten and their neighbours, subnormals,
 * DBL_MAX, carries across a power of ten) and random doubles of every magnitude, both
 * signs, at 1 to 17 digits.
 * The command's sources are no library: the file under test is compiled in here.
 */
#include "check.h"

#include "cli/numbers.c"

#include <float.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* A magnitude as its decimal digits: d[k] is the digit of 10^(EXP_TOP - k). Doubles
 * reach from 10^308 down to 10^-1074 (the last digit of 2^-1074). */
enum { EXP_TOP = 310, EXP_BOTTOM = -1080, N_PLACES = EXP_TOP - EXP_BOTTOM + 1 };
typedef struct digits {
    unsigned char d[N_PLACES];
} digits;

static bool set_digit(digits *a, int exponent, int value)
{
    if (exponent > EXP_TOP || exponent < EXP_BOTTOM)
        return false;
    a->d[EXP_TOP - exponent] = (unsigned char)value;
    return true;
}

/* a += k 10^exponent, k <= 9 */
static void add_at(digits *a, int exponent, int k)
{
    for (int i = EXP_TOP - exponent; k && i >= 0; i--) {
        int s = a->d[i] + k;
        a->d[i] = (unsigned char)(s % 10);
        k = s / 10;
    }
}

static int compare(const digits *a, const digits *b)
{
    return memcmp(a->d, b->d, sizeof a->d);
}

/* The exponent of the first non-zero digit; EXP_BOTTOM - 1 for zero. */
static int top_exponent(const digits *a)
{
    for (int i = 0; i < N_PLACES; i++)
        if (a->d[i])
            return EXP_TOP - i;
    return EXP_BOTTOM - 1;
}

/* |x| exactly: x = n 2^e with n odd; 2^e = 10^e 5^-e below 1. */
static void exact_digits(double x, digits *out)
{
    memset(out, 0, sizeof *out);
    x = fabs(x);
    if (x == 0)
        return;
    int e;
    double f = frexp(x, &e);
    uint64_t n = (uint64_t)ldexp(f, 53); /* an integer: 53 bits from x's top bit */
    e -= 53;
    for (; n % 2 == 0; n /= 2)
        e++;
    enum { BASE = 1000000000, N_LIMBS = 140 };
    uint32_t limb[N_LIMBS] = {(uint32_t)(n % BASE), (uint32_t)(n / BASE % BASE),
                              (uint32_t)(n / BASE / BASE)};
    int used = 3, shift = 0;
    for (int left = e >= 0 ? e : -e; left > 0;) {
        /* times 2^29 or 5^13 at a time, both below 2^31 */
        int step = e >= 0 ? (left < 29 ? left : 29) : (left < 13 ? left : 13);
        uint64_t factor = 1;
        for (int k = 0; k < step; k++)
            factor *= e >= 0 ? 2 : 5;
        uint64_t carry = 0;
        for (int k = 0; k < used; k++) {
            uint64_t v = limb[k] * factor + carry;
            limb[k] = (uint32_t)(v % BASE);
            carry = v / BASE;
        }
        while (carry) {
            limb[used++] = (uint32_t)(carry % BASE);
            carry /= BASE;
        }
        left -= step;
    }
    if (e < 0)
        shift = e;
    for (int k = 0; k < used; k++)
        for (int t = 0, v = (int)limb[k]; t < 9; t++, v /= 10)
            set_digit(out, 9 * k + t + shift, v % 10);
}

/* What the command printed, as a decimal: "-1.25e-07", "0.5", "123"; false if it is not
 * one (or "inf"). */
static bool read_printed(const char *s, bool *neg, digits *out, int *n_significant)
{
    memset(out, 0, sizeof *out);
    *neg = *s == '-';
    if (*neg)
        s++;
    char mantissa[64];
    int n = 0, before_point = -1;
    for (; (*s >= '0' && *s <= '9') || *s == '.'; s++) {
        if (*s == '.') {
            if (before_point >= 0)
                return false;
            before_point = n;
        } else if (n < (int)sizeof mantissa) {
            mantissa[n++] = *s;
        } else {
            return false;
        }
    }
    if (before_point < 0)
        before_point = n;
    if (n == 0)
        return false;
    long exponent = 0;
    if (*s == 'e') {
        char *end;
        exponent = strtol(s + 1, &end, 10);
        if (end == s + 1 || (s[1] != '+' && s[1] != '-'))
            return false;
        s = end;
    }
    if (*s)
        return false;
    int first = -1, last = -1;
    for (int k = 0; k < n; k++) {
        if (mantissa[k] != '0') {
            if (first < 0)
                first = k;
            last = k;
        }
        if (!set_digit(out, (int)exponent + before_point - 1 - k, mantissa[k] - '0'))
            return false;
    }
    *n_significant = first < 0 ? 1 : last - first + 1;
    return true;
}

/* Failures of one kind, and the first of them for the message. */
typedef struct tally {
    size_t n;
    char first[160];
} tally;

static void count(tally *t, double x, int p, const char *text)
{
    if (t->n++ == 0)
        snprintf(t->first, sizeof t->first, " (first: %.17g at %d digits -> '%s')", x, p, text);
}

typedef struct tallies {
    size_t values;
    tally not_decimal, too_many_digits, wrong_side, too_far, exact_changed, not_g_style,
        wrong_read_back, nearest_not_g, no_round_trip;
    tally not_nearest_on_side; /* the p-digit decimal next to x on its side, or a unit beyond */
} tallies;

static const int test_digits[] = {17, 16, 15, 10, 6, 2, 1};
enum { N_TEST_DIGITS = sizeof test_digits / sizeof *test_digits };
static tallies tallied[3][N_TEST_DIGITS]; /* by rounding, then digits */

static void check_value(double x)
{
    digits exact_x;
    exact_digits(x, &exact_x);
    int top_x = top_exponent(&exact_x);
    bool x_neg = signbit(x) != 0;
    for (int r = CLI_NEAREST; r <= CLI_UP; r++) {
        for (int i = 0; i < N_TEST_DIGITS; i++) {
            int p = test_digits[i];
            tallies *t = &tallied[r][i];
            t->values++;
            char text[CLI_NUMBER_SIZE];
            cli_number(text, x, p, (cli_rounding)r);
            double back = strtod(text, NULL);
            if (r == CLI_DOWN ? !(back <= x) : r == CLI_UP ? !(back >= x) : false)
                count(&t->wrong_read_back, x, p, text);
            if (r == CLI_NEAREST) {
                char g[64];
                snprintf(g, sizeof g, "%.*g", p, x);
                if (strcmp(g, text) != 0)
                    count(&t->nearest_not_g, x, p, text);
                if (p == CLI_ROUND_TRIP_DIGITS && memcmp(&back, &x, sizeof x) != 0)
                    count(&t->no_round_trip, x, p, text);
            }
            bool neg;
            digits printed;
            int n_sig;
            if (!read_printed(text, &neg, &printed, &n_sig)) {
                count(&t->not_decimal, x, p, text);
                continue;
            }
            if (n_sig > p)
                count(&t->too_many_digits, x, p, text);
            /* a p-digit decimal goes through a double and back unchanged up to 15 digits,
             * where doubles have their 53 bits (not subnormal, not past DBL_MAX) */
            if (p <= 15 && isfinite(back) && fabs(back) >= DBL_MIN) {
                char g[64];
                snprintf(g, sizeof g, "%.*g", p, back);
                if (strcmp(g, text) != 0)
                    count(&t->not_g_style, x, p, text);
            }
            int c = compare(&printed, &exact_x); /* of the magnitudes */
            bool zero = top_x < EXP_BOTTOM;
            if (!zero && neg != x_neg && top_exponent(&printed) >= EXP_BOTTOM) {
                count(&t->wrong_side, x, p, text);
                continue;
            }
            /* exact: x has at most p significant digits */
            digits truncated = exact_x;
            for (int k = 0; k < N_PLACES; k++)
                if (EXP_TOP - k < top_x - p + 1)
                    truncated.d[k] = 0;
            if (compare(&truncated, &exact_x) == 0) {
                char g[64];
                snprintf(g, sizeof g, "%.*g", p, x);
                if (c != 0 || neg != x_neg || strcmp(g, text) != 0)
                    count(&t->exact_changed, x, p, text);
                continue;
            }
            if (r == CLI_NEAREST)
                continue; /* rounding to the nearest: %.*g's, compared above */
            /* away: the printed magnitude at least |x| (a lower bound below 0, an upper one
             * above); toward zero: at most |x| */
            bool away = (r == CLI_UP) != x_neg;
            if (away ? c < 0 : c > 0)
                count(&t->wrong_side, x, p, text);
            /* within two units of x's p-th digit: |smaller| + 2 units > |larger| */
            digits nearer = away ? exact_x : printed;
            add_at(&nearer, top_x - p + 1, 2);
            if (compare(&nearer, away ? &printed : &exact_x) <= 0)
                count(&t->too_far, x, p, text);
            digits best = truncated; /* toward zero; away: one unit more */
            if (away)
                add_at(&best, top_x - p + 1, 1);
            if (compare(&printed, &best) != 0)
                count(&t->not_nearest_on_side, x, p, text);
        }
    }
}

/* a < b: -1, 0, 1, for signed decimals (-0 = 0) */
static int compare_signed(bool neg_a, const digits *a, bool neg_b, const digits *b)
{
    bool zero_a = top_exponent(a) < EXP_BOTTOM, zero_b = top_exponent(b) < EXP_BOTTOM;
    int sa = zero_a ? 0 : neg_a ? -1 : 1, sb = zero_b ? 0 : neg_b ? -1 : 1;
    if (sa != sb)
        return sa < sb ? -1 : 1;
    int c = compare(a, b);
    return sa < 0 ? -c : c;
}

/* The nearest decimal lies between the bounds, x's own ones: so the printed estimate of
 * a pair lies in its printed interval, also where it is one of the computed bounds. */
static tally outside_bounds[N_TEST_DIGITS];

static void check_nearest_between(double x)
{
    for (int i = 0; i < N_TEST_DIGITS; i++) {
        bool neg[3];
        digits printed[3];
        char text[3][CLI_NUMBER_SIZE];
        int n_sig;
        bool read = true;
        for (int r = CLI_NEAREST; r <= CLI_UP; r++) {
            cli_number(text[r], x, test_digits[i], (cli_rounding)r);
            read = read_printed(text[r], &neg[r], &printed[r], &n_sig) && read;
        }
        if (read && (compare_signed(neg[CLI_DOWN], &printed[CLI_DOWN], neg[CLI_NEAREST],
                                    &printed[CLI_NEAREST]) > 0 ||
                     compare_signed(neg[CLI_NEAREST], &printed[CLI_NEAREST], neg[CLI_UP],
                                    &printed[CLI_UP]) > 0))
            count(&outside_bounds[i], x, test_digits[i], text[CLI_NEAREST]);
    }
}

static uint64_t rng_state = 0x2385a7c3d1f0e9b1u;

static uint64_t next_random(void) /* splitmix64 */
{
    uint64_t z = (rng_state += 0x9e3779b97f4a7c15u);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9u;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebu;
    return z ^ (z >> 31);
}

static double uniform(void)
{
    return (double)(next_random() >> 11) * 0x1p-53;
}

static void check_value_both_signs(double x)
{
    check_value(x);
    check_value(-x);
    check_nearest_between(x);
    check_nearest_between(-x);
}

static size_t check_edge_cases(void)
{
    size_t n = 0;
    static const double fixed[] = {0.0,
                                   1.0,
                                   1.5,
                                   2.0,
                                   0.25,
                                   0.1,
                                   0.2,
                                   0.3,
                                   1.0 / 3.0,
                                   2.0 / 3.0,
                                   10.0,
                                   100.0,
                                   1e22,
                                   1e23,
                                   123456.0,
                                   1234567.0,
                                   123456.5,
                                   999999.0,
                                   999999.5,
                                   9999995.0,
                                   0.999999999,
                                   0.9999995,
                                   9.9999999999999982,
                                   99999999999999999.0,
                                   1e-4,
                                   1e-5,
                                   0.000123456,
                                   0.00012345650000000001,
                                   12345678901234567.0,
                                   2.385,
                                   41.25,
                                   1.2154643816481354,
                                   0.72874079579328877,
                                   DBL_MAX,
                                   DBL_MIN,
                                   DBL_TRUE_MIN,
                                   3 * DBL_TRUE_MIN,
                                   DBL_MIN - DBL_TRUE_MIN,
                                   0x1.fffffffffffffp-1,
                                   0x1.0000000000001p0,
                                   4.9406564584124654e-324,
                                   2.2250738585072009e-308,
                                   1.7976931348623157e308,
                                   5e-324,
                                   1e-300,
                                   1e300};
    for (size_t k = 0; k < sizeof fixed / sizeof *fixed; k++, n++)
        check_value_both_signs(fixed[k]);
    /* powers of two, where the spacing of doubles halves below, and their neighbours */
    for (int e = -1074; e <= 1023; e++, n += 3) {
        double x = ldexp(1.0, e);
        check_value_both_signs(x);
        check_value_both_signs(nextafter(x, 0));
        check_value_both_signs(nextafter(x, INFINITY));
    }
    /* powers of ten, where decimals change spacing, and their neighbours */
    for (int e = -30; e <= 30; e++, n += 3) {
        char text[16];
        snprintf(text, sizeof text, "1e%d", e);
        double x = strtod(text, NULL);
        check_value_both_signs(x);
        check_value_both_signs(nextafter(x, 0));
        check_value_both_signs(nextafter(x, INFINITY));
    }
    return 2 * n;
}

static size_t check_random(size_t n)
{
    size_t checked = 0;
    for (size_t k = 0; k < n; k++, checked += 4) {
        /* a magnitude 1e-300..1e300, evenly in its logarithm */
        check_value_both_signs(pow(10.0, -300.0 + 600.0 * uniform()) * (1.0 + uniform()));
        /* and any finite double, subnormals included, from its bits */
        uint64_t bits = next_random();
        double x;
        memcpy(&x, &bits, sizeof x);
        if (isfinite(x)) {
            check_value(x);
            checked++;
        }
        /* and one of a few digits, as coordinates and lengths often are */
        check_value_both_signs(floor(uniform() * 1e6) / 64.0);
    }
    return checked;
}

static void check_fixed_texts(void)
{
    printf("-- texts\n");
    static const struct {
        double x;
        int digits;
        cli_rounding rounding;
        const char *want;
    } cases[] = {
        {0.0, 17, CLI_DOWN, "0"},
        {0.0, 17, CLI_UP, "0"},
        {0.0, 6, CLI_DOWN, "0"},
        {-0.0, 17, CLI_NEAREST, "-0"},
        {INFINITY, 17, CLI_DOWN, "inf"},
        {-INFINITY, 17, CLI_UP, "-inf"},
        {NAN, 17, CLI_NEAREST, "nan"},
        {1.5, 17, CLI_DOWN, "1.5"},
        {1.5, 6, CLI_UP, "1.5"},
        {-2.0, 6, CLI_DOWN, "-2"},
        {0.1, 17, CLI_NEAREST, "0.10000000000000001"},
        {0.1, 17, CLI_DOWN, "0.1"},
        {0.1, 17, CLI_UP, "0.10000000000000001"},
        {0.1, 6, CLI_DOWN, "0.1"},
        {0.1, 6, CLI_UP, "0.100001"},
        {-0.1, 6, CLI_DOWN, "-0.100001"},
        {1.0 / 3.0, 6, CLI_DOWN, "0.333333"},
        {1.0 / 3.0, 6, CLI_UP, "0.333334"},
        {2.0 / 3.0, 6, CLI_DOWN, "0.666666"},
        {2.0 / 3.0, 6, CLI_UP, "0.666667"},
        {999999.5, 6, CLI_DOWN, "999999"},
        {999999.5, 6, CLI_UP, "1e+06"},
        {1234567.0, 6, CLI_DOWN, "1.23456e+06"},
        {1234567.0, 6, CLI_UP, "1.23457e+06"},
        {1e-5, 6, CLI_NEAREST, "1e-05"},
        {0.72874079506454791, 6, CLI_DOWN, "0.72874"},
        {0.72874079506454791, 6, CLI_UP, "0.728741"},
    };
    for (size_t k = 0; k < sizeof cases / sizeof *cases; k++) {
        char text[CLI_NUMBER_SIZE];
        cli_number(text, cases[k].x, cases[k].digits, cases[k].rounding);
        static const char *const names[] = {"nearest", "down", "up"};
        CHECK(strcmp(text, cases[k].want) == 0, "%.17g, %d digits, %s: '%s' (want '%s')",
              cases[k].x, cases[k].digits, names[cases[k].rounding], text, cases[k].want);
    }
}

/* The bounds are the p-digit decimal next to x on their side unless strtold left the
 * side open (numbers.c, step 3): where long double is wider than double, for a decimal
 * within about 5e-20 relative of x, at most one value in a thousand here. */
static void report_nearest_on_side(void)
{
    static const char *const names[] = {"nearest", "down", "up"};
    for (int r = CLI_DOWN; r <= CLI_UP; r++) {
        for (int i = 0; i < N_TEST_DIGITS; i++) {
            const tallies *t = &tallied[r][i];
            if (LDBL_MANT_DIG > DBL_MANT_DIG)
                CHECK(t->not_nearest_on_side.n <= t->values / 1000,
                      "%s, %d digits: %zu of %zu "
                      "values a unit beyond the decimal next to them%s",
                      names[r], test_digits[i], t->not_nearest_on_side.n, t->values,
                      t->not_nearest_on_side.first);
            else
                printf("     %s, %d digits: %zu of %zu values a unit beyond the decimal next "
                       "to them (long double is double here)\n",
                       names[r], test_digits[i], t->not_nearest_on_side.n, t->values);
        }
    }
}

/* decimal_is_double against the integers 2^52..10^17 (those whose odd part is at
 * least 2^53 are no doubles), and against the exact expansion of the double each decimal
 * reads as: doubles that are integers in that range, dyadic fractions, powers of ten and
 * random doubles, each at 1 to 17 digits. */
static void check_decimal_is_double(void)
{
    printf("-- which decimals are doubles\n");
    size_t n = 0, wrong = 0, doubles = 0;
    char first[160] = "";
    /* integers written out, odd ones past 2^53 among them: their digits as %.*e's */
    for (int k = 0; k < 100000; k++, n++) {
        uint64_t v = next_random() % (UINT64_C(100000000000000000) - (UINT64_C(1) << 52)) +
                     (UINT64_C(1) << 52);
        char text[24], e[48];
        int len = snprintf(text, sizeof text, "%llu", (unsigned long long)v);
        snprintf(e, sizeof e, "%c.%se+%02d", text[0], text + 1, len - 1);
        decimal d;
        read_decimal(e, len, &d);
        bool is_double = (v >> __builtin_ctzll(v)) < (UINT64_C(1) << 53);
        doubles += is_double;
        if (decimal_is_double(&d) != is_double && wrong++ == 0)
            snprintf(first, sizeof first, " (first: '%s', a double: %d)", e, is_double);
    }
    for (int k = 0; k < 60000; k++) {
        double x;
        switch (k % 4) {
        case 0:
            x = (double)(next_random() % (UINT64_C(100000000000000000) - (UINT64_C(1) << 52)) +
                         (UINT64_C(1) << 52));
            break;
        case 1: x = ldexp((double)(next_random() >> 40), -(int)(next_random() % 80)); break;
        case 2: x = pow(10.0, (double)(k / 4 % 70) - 30.0); break;
        default: x = pow(10.0, -300.0 + 600.0 * uniform()) * (1.0 + uniform()); break;
        }
        for (int p = 1; p <= CLI_ROUND_TRIP_DIGITS; p++, n++) {
            char e[CLI_NUMBER_SIZE];
            snprintf(e, sizeof e, "%.*e", p - 1, x);
            decimal d;
            read_decimal(e, p, &d);
            bool neg;
            digits printed, exact_back;
            int n_sig;
            read_printed(e, &neg, &printed, &n_sig);
            exact_digits(strtod(e, NULL), &exact_back);
            bool is_double = compare(&printed, &exact_back) == 0;
            doubles += is_double;
            if (decimal_is_double(&d) != is_double && wrong++ == 0)
                snprintf(first, sizeof first, " (first: '%s', a double: %d)", e, is_double);
        }
    }
    CHECK(wrong == 0, "decimal_is_double wrong on %zu of %zu decimals (%zu of them doubles)%s",
          wrong, n, doubles, first);
}

static void report_nearest_between(void)
{
    for (int i = 0; i < N_TEST_DIGITS; i++)
        CHECK(outside_bounds[i].n == 0,
              "%d digits: %zu values' nearest decimal below their "
              "rounding down or above their rounding up%s",
              test_digits[i], outside_bounds[i].n, outside_bounds[i].first);
}

static void report(void)
{
    static const char *const names[] = {"nearest", "down", "up"};
    for (int r = CLI_NEAREST; r <= CLI_UP; r++) {
        for (int i = 0; i < N_TEST_DIGITS; i++) {
            const tallies *t = &tallied[r][i];
            const struct {
                const tally *t;
                const char *what;
            } kinds[] = {
                {&t->not_decimal, "not a decimal"},
                {&t->too_many_digits, "with more significant digits than asked"},
                {&t->not_g_style, "not as %.*g writes a decimal"},
                {&t->exact_changed, "held exactly by the digits, yet not %.*g's text"},
                {&t->wrong_side, r == CLI_NEAREST ? "of the wrong sign"
                                 : r == CLI_DOWN  ? "above the value (exact comparison)"
                                                  : "below the value (exact comparison)"},
                {&t->too_far, "two units of the last digit or more from the value"},
                {&t->wrong_read_back,
                 r == CLI_DOWN ? "reading back above the value" : "reading back below the value"},
                {&t->nearest_not_g, "not %.*g's text"},
                {&t->no_round_trip, "not reading back as the same bits"},
            };
            for (size_t k = 0; k < sizeof kinds / sizeof *kinds; k++) {
                bool applies =
                    r == CLI_NEAREST
                        ? kinds[k].t != &t->too_far && kinds[k].t != &t->wrong_read_back
                        : kinds[k].t != &t->nearest_not_g && kinds[k].t != &t->no_round_trip;
                if (kinds[k].t == &t->no_round_trip && test_digits[i] != CLI_ROUND_TRIP_DIGITS)
                    applies = false;
                if (kinds[k].t == &t->not_g_style && test_digits[i] > 15)
                    applies = false;
                if (applies)
                    CHECK(kinds[k].t->n == 0, "%s, %d digits: %zu of %zu values %s%s", names[r],
                          test_digits[i], kinds[k].t->n, t->values, kinds[k].what,
                          kinds[k].t->first);
            }
        }
    }
}

int main(void)
{
    check_fixed_texts();
    check_decimal_is_double();
    printf("-- every rounding and digit count against the exact expansions\n");
    size_t n_edge = check_edge_cases();
    size_t n_random = check_random(4000);
    printf("     %zu edge cases, %zu random values\n", n_edge, n_random);
    report();
    report_nearest_on_side();
    report_nearest_between();
    return check_report("test_cli_numbers");
}
