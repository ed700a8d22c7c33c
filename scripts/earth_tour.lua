-- From orbit down to the Alps at sunrise.
--   orrery run scripts/earth_tour.lua --headless --frames 300 --out /tmp/tour
-- The camera descends along a smooth path (on the sphere and in altitude, easing in and
-- out) while the sun rises over the eastern horizon; both run in simulation time.
local earth = orrery.planet("earth")
local cam = orrery.camera{lat_deg = 30, lon_deg = -10, alt_m = 2.0e7, heading_deg = 60,
                          pitch_deg = -90, fov_deg = 50}
orrery.sun{zenith_deg = 96, azimuth_deg = 95}   -- the sun just below the horizon
orrery.settings.exposure = 10

orrery.spawn(function()
  -- Sunrise over the Alps, during the second half of the flight.
  wait(4)
  orrery.sun():animate{to = {zenith_deg = 82, azimuth_deg = 100}, duration_s = 6}
end)

cam:fly({
  {t = 0, lat_deg = 30, lon_deg = -10, alt_m = 2.0e7, heading_deg = 60, pitch_deg = -90},
  {t = 4, lat_deg = 42, lon_deg = 2, alt_m = 1.5e6, heading_deg = 70, pitch_deg = -60},
  {t = 8, lat_deg = 45.6, lon_deg = 7.0, alt_m = 3.0e4, heading_deg = 80, pitch_deg = -15},
  {t = 10, lat_deg = 45.95, lon_deg = 7.55, alt_m = 4500, heading_deg = 95, pitch_deg = 2},
})
print(string.format("earth_tour: arrived over the Alps at t = %.2f s (%s)", orrery.time(), earth.name))
