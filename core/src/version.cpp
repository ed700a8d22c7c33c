#include "orrery/core/version.h"
#ifndef ORRERY_VERSION
#define ORRERY_VERSION "0.0.0"
#endif
namespace orrery {
const char* version_string() { return ORRERY_VERSION; }
}
