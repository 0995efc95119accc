/*
 * geobound's perceptual colour map. Colours are laid out in Oklab (Ottosson 2020), a
 * perceptually uniform space: lightness rises linearly from 0.32 to 0.94 while the hue
 * turns from blue (265 degrees) through teal and green to yellow (95 degrees), so equal
 * steps in value look like equal steps in colour and the map reads correctly in grey.
 * Colours outside the sRGB gamut are clipped per channel.
 */
#include "core/core.h"

#include <math.h>

static double srgb_gamma(double linear)
{
    if (linear <= 0.0)
        return 0.0;
    if (linear >= 1.0)
        return 1.0;
    return linear <= 0.0031308 ? 12.92 * linear : 1.055 * pow(linear, 1.0 / 2.4) - 0.055;
}

static void oklab_to_rgb(double L, double a, double b, uint8_t *rgb)
{
    double l_ = L + 0.3963377774 * a + 0.2158037573 * b;
    double m_ = L - 0.1055613458 * a - 0.0638541728 * b;
    double s_ = L - 0.0894841775 * a - 1.2914855480 * b;
    double l = l_ * l_ * l_, m = m_ * m_ * m_, s = s_ * s_ * s_;
    double lin[3] = {4.0767416621 * l - 3.3077115913 * m + 0.2309699292 * s,
                     -1.2684380046 * l + 2.6097574011 * m - 0.3413193965 * s,
                     -0.0041960863 * l - 0.7034186147 * m + 1.7076147010 * s};
    for (int k = 0; k < 3; k++)
        rgb[k] = (uint8_t)lrint(255.0 * srgb_gamma(lin[k]));
}

void geob_colormap(const double *values, size_t n, double lo, double hi, uint8_t *rgb)
{
    double span = hi - lo;
    for (size_t i = 0; i < n; i++) {
        uint8_t *c = rgb + 3 * i;
        if (!isfinite(values[i])) {
            c[0] = c[1] = c[2] = 128;
            continue;
        }
        double t = span > 0 ? (values[i] - lo) / span : 0.0;
        t = t < 0 ? 0 : t > 1 ? 1 : t;
        double L = 0.32 + 0.62 * t;
        double hue = (265.0 - 170.0 * t) * (GEOB_PI / 180.0);
        double chroma = 0.09 + 0.05 * sin(GEOB_PI * t);
        oklab_to_rgb(L, chroma * cos(hue), chroma * sin(hue), c);
    }
}
