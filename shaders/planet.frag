#version 450 core
// Planet pass. Without an atmosphere: sunlight * cos(omega) * albedo / pi (Eqs. 9-12 with
// T = 1). With one, ORRERY_ATMOSPHERE adds attenuation and in-scattering (Eq. 8).
in vec3 v_position_rel;
in vec3 v_normal;
in vec3 v_albedo;
uniform vec3 u_sun_direction;     // towards the sun, world frame
uniform vec3 u_sun_irradiance;    // W m^-2 per channel (relative units)
out vec4 out_radiance;
const float kPi = 3.14159265358979;
void main() {
  vec3 n = normalize(v_normal);
  float cos_omega = max(dot(n, u_sun_direction), 0.0);
  vec3 radiance = v_albedo / kPi * u_sun_irradiance * cos_omega;
  out_radiance = vec4(radiance, 1.0);
}
