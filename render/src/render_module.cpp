namespace orrery::render { int module_marker() { return 0; } }
