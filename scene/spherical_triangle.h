// Sampling a triangle uniformly in the solid angle it subtends (Arvo 1995, "Stratified
// Sampling of Spherical Triangles"): for next-event estimation from nearby large emitters,
// where uniform area sampling wastes samples on the far, foreshortened parts.
#pragma once

#include "core/math.h"

namespace twopass {

// Solid angle (sr) of triangle (p0, p1, p2) seen from `reference` (Van Oosterom &
// Strackee 1983); 0 when degenerate. Computed in double precision.
double sphericalTriangleSolidAngle(Vec3 reference, Vec3 p0, Vec3 p1, Vec3 p2);

// A unit direction from `reference`, uniform over the solid angle of the triangle, from
// u in [0,1)^2. `solidAngle` is sphericalTriangleSolidAngle of the same triangle, which the
// caller has computed already for the pdf: the sampling then needs the angle at p0 only, and
// no inverse trigonometric function. The caller checks the solid angle is large enough to
// sample this way (float rounding dominates below ~1e-4 sr).
Vec3 sampleSphericalTriangle(Vec3 reference, Vec3 p0, Vec3 p1, Vec3 p2, double solidAngle, Vec2 u);

}  // namespace twopass
