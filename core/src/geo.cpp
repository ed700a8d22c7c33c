#include "orrery/core/geo.h"

#include <algorithm>
#include <cmath>

#include <glm/geometric.hpp>
#include <glm/mat3x3.hpp>

namespace orrery::geo {

glm::dvec3 unit_from_lat_lon(double lat, double lon) {
  return {std::cos(lat) * std::cos(lon), std::cos(lat) * std::sin(lon), std::sin(lat)};
}

glm::dvec3 position_from_lat_lon_alt(double lat, double lon, double alt_m, double radius_m) {
  return unit_from_lat_lon(lat, lon) * (radius_m + alt_m);
}

LatLonAlt lat_lon_alt_from_position(const glm::dvec3& p, double radius_m) {
  double r = glm::length(p);
  if (r == 0.0) return {0.0, 0.0, -radius_m};
  return {std::asin(std::clamp(p.z / r, -1.0, 1.0)), std::atan2(p.y, p.x), r - radius_m};
}

Enu enu_at(const glm::dvec3& p) {
  glm::dvec3 up = glm::normalize(p);
  // east = z x up; near the poles fall back to the +Y/-X meridian so the frame stays defined.
  glm::dvec3 east = glm::cross(glm::dvec3(0, 0, 1), up);
  double len = glm::length(east);
  if (len < 1e-12) east = glm::dvec3(0, 1, 0);
  else east /= len;
  glm::dvec3 north = glm::cross(up, east);
  return {east, north, up};
}

glm::dvec3 direction_from_heading_pitch(const glm::dvec3& p, double heading, double pitch) {
  Enu f = enu_at(p);
  glm::dvec3 horizontal = f.north * std::cos(heading) + f.east * std::sin(heading);
  return glm::normalize(horizontal * std::cos(pitch) + f.up * std::sin(pitch));
}

glm::dvec3 direction_from_zenith_azimuth(const glm::dvec3& p, double zenith, double azimuth) {
  return direction_from_heading_pitch(p, azimuth, kPi / 2 - zenith);
}

glm::dquat look_rotation(const glm::dvec3& forward_in, const glm::dvec3& up_hint) {
  glm::dvec3 forward = glm::normalize(forward_in);
  glm::dvec3 right = glm::cross(forward, up_hint);
  if (glm::length(right) < 1e-9) {
    // Looking along the hint: pick any perpendicular.
    glm::dvec3 alt = std::abs(forward.z) < 0.9 ? glm::dvec3(0, 0, 1) : glm::dvec3(1, 0, 0);
    right = glm::cross(forward, alt);
  }
  right = glm::normalize(right);
  glm::dvec3 up = glm::cross(right, forward);
  glm::dmat3 m(right, up, -forward);  // columns: camera x, y, z in world
  return glm::quat_cast(m);
}

glm::dvec3 sun_direction_at(double day_of_year, double hours, const Calendar& c) {
  // Solar longitude from the equinox, then the declination of the sub-solar point.
  double ls = 2 * kPi * (day_of_year - c.equinox_day) / c.year_days;
  double declination = std::asin(std::sin(deg_to_rad(c.obliquity_deg)) * std::sin(ls));
  // Noon at longitude 0 when hours = day_hours / 2; the sub-solar point moves west.
  double subsolar_lon = -2 * kPi * (hours / c.day_hours - 0.5);
  return unit_from_lat_lon(declination, subsolar_lon);
}

}  // namespace orrery::geo
