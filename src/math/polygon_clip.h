// The area of a polygon inside a rectangle: eq. 23 for a straight-edged (or finely polygonised) iris.
#pragma once
#include <vector>

#include "psf/pixel_integration.h"

namespace focus::detail {

struct Point2 {
    double x, y;
};

/// Area of `polygon` (vertices in order, either orientation; a simple polygon) inside `rect`: Sutherland–Hodgman
/// clipping against the rectangle's four sides, then the shoelace formula. Exact up to rounding.
double polygonAreaInRect(const std::vector<Point2>& polygon, const Rect& rect);

}  // namespace focus::detail
