-- A low pass along Valles Marineris on Mars in the afternoon.
--   orrery run scripts/mars_valles.lua --headless --frames 240 --out /tmp/mars
local mars = orrery.planet("mars")
local cam = orrery.camera{lat_deg = -8, lon_deg = -85, alt_m = 4.0e5, heading_deg = 90,
                          pitch_deg = -35, fov_deg = 60}
orrery.sun{zenith_deg = 60, azimuth_deg = 250}

orrery.spawn(function()
  -- The afternoon goes on: the sun sinks towards the west while we fly.
  orrery.sun():animate{to = {zenith_deg = 80, azimuth_deg = 265}, duration_s = 8}
end)

cam:fly({
  {t = 0, lat_deg = -8, lon_deg = -85, alt_m = 4.0e5, heading_deg = 90, pitch_deg = -35},
  {t = 3, lat_deg = -9, lon_deg = -75, alt_m = 6.0e4, heading_deg = 95, pitch_deg = -12},
  {t = 8, lat_deg = -10, lon_deg = -60, alt_m = 1.2e4, heading_deg = 100, pitch_deg = -4},
})
print(string.format("mars_valles: %s, sun zenith %.1f deg", mars.name, orrery.sun().zenith_deg))
