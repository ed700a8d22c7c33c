// Placeholder translation unit so the module links before its sources land.
namespace orrery::scripting {
int module_marker() { return 0; }
}
