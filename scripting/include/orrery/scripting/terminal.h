#pragma once
// The terminal REPL around the console core: line editing, history (~/.orrery_history)
// and Tab completion through libedit when stdin is a terminal; plain line reading
// otherwise (exit 0 at end of input). Ctrl-C stops a running script, or clears the line.
#include "orrery/scripting/console.h"

namespace orrery::scripting {

// Runs until end of input; returns the exit status (0).
int run_terminal(ScriptHost& host, Console& console);

}  // namespace orrery::scripting
