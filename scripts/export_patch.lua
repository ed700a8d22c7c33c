-- Exports the Matterhorn area as a binary glTF patch (same options as orrery export-gltf).
--   orrery run scripts/export_patch.lua --headless --out /tmp/patch
local earth = orrery.planet("earth")
local file = earth.terrain:export_gltf{lat_deg = 45.9763, lon_deg = 7.6586, size_m = 8000,
                                       spacing_m = 30, skirts = false, out = "matterhorn.glb"}
print("export_patch: wrote " .. tostring(file))
