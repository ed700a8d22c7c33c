-- Scenarios in simulation time: wait, spawn, camera paths, sun animation.
orrery.planet("earth")
local cam = orrery.camera{lat_deg = 0, lon_deg = 0, alt_m = 1e6}
local t0 = orrery.time()
wait(0.5)
expect_near(orrery.time() - t0, 0.5, 1e-9, "a top-level wait advances simulation time")

local log = {}
orrery.spawn(function()
  log[#log + 1] = "a0"
  wait(1)
  log[#log + 1] = "a1"
end)
orrery.spawn(function()
  log[#log + 1] = "b0"
  wait(0.5)
  log[#log + 1] = "b1"
end)
expect_true(table.concat(log, ",") == "a0,b0", "tasks start at once")
wait(0.6)
expect_true(table.concat(log, ",") == "a0,b0,b1", "b resumes after 0.5 s of simulation time")
wait(0.5)
expect_true(table.concat(log, ",") == "a0,b0,b1,a1", "a resumes after 1 s")
expect_error(function() wait(-1) end, "wait: seconds = -1")
expect_error(function() coroutine.wrap(function() wait(1) end)() end, "orrery.spawn")

-- Paths: through the keys, smooth, easing in and out, never below the lowest key.
local path = orrery.path({
  {t = 0, lat_deg = 0, lon_deg = 0, alt_m = 1e7},
  {t = 5, lat_deg = 30, lon_deg = 20, alt_m = 1e5},
  {t = 10, lat_deg = 46, lon_deg = 7.6, alt_m = 3000, heading_deg = 90},
})
expect_near(path.duration_s, 10, 0)
local k = path:at(5)
expect_near(k.lat_deg, 30, 1e-9, "passes through keys")
expect_near(k.alt_m, 1e5, 1e-3)
local e = path:at(10)
expect_near(e.alt_m, 3000, 1e-6)
expect_near(e.lon_deg, 7.6, 1e-9)
local function speed(t, dt) -- great-circle degrees per second
  local p, q = path:at(t), path:at(t + dt)
  local function v(s)
    local la, lo = math.rad(s.lat_deg), math.rad(s.lon_deg)
    return {math.cos(la) * math.cos(lo), math.cos(la) * math.sin(lo), math.sin(la)}
  end
  local a, b = v(p), v(q)
  local dot = math.min(1, a[1] * b[1] + a[2] * b[2] + a[3] * b[3])
  return math.deg(math.acos(dot)) / dt
end
expect_true(speed(0, 0.01) < 0.1 * speed(2.5, 0.01), "eases in")
expect_true(speed(9.99, 0.01) < 0.1 * speed(7.5, 0.01), "eases out")
local min_alt, max_jump, prev = math.huge, 0, nil
for i = 0, 1000 do
  local s = path:at(i / 100)
  min_alt = math.min(min_alt, s.alt_m)
  if prev then max_jump = math.max(max_jump, math.abs(s.lat_deg - prev.lat_deg) + math.abs(s.lon_deg - prev.lon_deg)) end
  prev = s
end
expect_true(min_alt >= 3000 - 1e-6, "altitude never dips below the lowest key")
expect_true(max_jump < 0.2, "no jumps between samples 10 ms apart")

-- Flying a camera takes that much simulation time and ends on the last key.
local start = orrery.time()
cam:fly({{t = 0, lat_deg = 0, lon_deg = 0, alt_m = 1e6}, {t = 2, lat_deg = 10, lon_deg = 10, alt_m = 5e4, pitch_deg = -20}})
expect_near(orrery.time() - start, 2, 1e-6, "fly lasts its duration")
expect_near(cam.lat_deg, 10, 1e-6)
expect_near(cam.alt_m, 5e4, 1e-3)
expect_near(cam.pitch_deg, -20, 1e-6)

-- A sunrise: zenith angle falls through 90 degrees.
local sun = orrery.sun{zenith_deg = 95, azimuth_deg = 90}
expect_near(sun.zenith_deg, 95, 1e-9)
sun:animate{to = {zenith_deg = 80, azimuth_deg = 100}, duration_s = 1}
expect_near(sun.zenith_deg, 80, 1e-6, "sun animated to its target")
expect_near(sun.azimuth_deg, 100, 1e-6)
