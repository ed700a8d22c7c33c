#pragma once
namespace orrery {
const char* version_string();
}
