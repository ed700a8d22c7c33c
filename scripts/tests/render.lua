-- orrery.render runs one frame, draws it and writes the PNG into the output directory.
orrery.planet("earth")
orrery.camera{lat_deg = 45, lon_deg = 7, alt_m = 4e6, pitch_deg = -60}
orrery.sun{zenith_deg = 40, azimuth_deg = 120}
local file = orrery.render{64, 48, out = "render_test.png"}
expect_true(type(file) == "string" and file:find("render_test.png", 1, true), "returns the path written")
local s = orrery.stats()
expect_true(s.draw_calls > 0, "the frame drew something")
local before = s.backend_draw_calls
orrery.step(0)
expect_true(orrery.stats().backend_draw_calls == before, "orrery.step draws nothing (the backend's own count)")
orrery.render{width = 64, height = 48}
expect_true(orrery.stats().backend_draw_calls > before, "orrery.render draws")
expect_error(function() orrery.render{0, 48} end, "width = 0 is outside [1, 16384]")
expect_error(function() orrery.render{64, 48, out = 5} end, "out must be a string")
-- HDR output: OpenEXR when the name ends in .exr (tests/scripting/cli_scripting.sh reads it back).
local exr = orrery.render{16, 12, out = "render_test.exr"}
expect_true(exr:find("render_test.exr", 1, true) ~= nil, "writes EXR")
