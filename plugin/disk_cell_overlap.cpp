#include "disk_cell_overlap.h"

#include <algorithm>
#include <cmath>

namespace {

// Antiderivative of sqrt(r^2 - x^2) on [-r, r].
double half_chord_integral(double r, double x)
{
  const double s = std::sqrt(std::max(0.0, r * r - x * x));
  return 0.5 * (x * s + r * r * std::asin(std::clamp(x / r, -1.0, 1.0)));
}

// Integral of sqrt(r^2 - x^2) over [a, b]; zero when b <= a.
double chord_area(double r, double a, double b)
{
  if (b <= a) return 0.0;
  return half_chord_integral(r, b) - half_chord_integral(r, a);
}

// Area of the disk in the quadrant {x <= a, y <= b}. The rectangle area follows by
// inclusion-exclusion over its four corners, which keeps every case in one formula.
double corner_area(double r, double a, double b)
{
  const double xa = std::clamp(a, -r, r);
  if (xa <= -r || b <= -r) return 0.0;
  if (b >= r) return 2.0 * chord_area(r, -r, xa);

  // For |x| < xb the disk's upper boundary lies above y = b.
  const double xb = std::sqrt(r * r - b * b);
  const double lo = -xb, hi = std::min(xa, xb);
  double area = 0.0;
  if (hi > lo) area += b * (hi - lo) + chord_area(r, lo, hi);
  if (b > 0.0) {
    // Where the disk lies entirely below y = b, the whole chord counts.
    area += 2.0 * chord_area(r, -r, std::min(xa, -xb));
    area += 2.0 * chord_area(r, xb, xa);
  }
  return area;
}

}    // namespace

double cavein::disk_rectangle_overlap(double r, double x0, double x1, double y0, double y1)
{
  if (r <= 0.0 || x1 <= x0 || y1 <= y0) return 0.0;
  const double area = corner_area(r, x1, y1) - corner_area(r, x0, y1) - corner_area(r, x1, y0) +
      corner_area(r, x0, y0);
  return std::max(0.0, area);
}
