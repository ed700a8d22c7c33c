#include "orrery/core/log.h"

#include <cstdio>

#include "orrery/core/error.h"

namespace orrery {

const char* to_string(LogLevel level) {
  switch (level) {
    case LogLevel::debug: return "debug";
    case LogLevel::info: return "info";
    case LogLevel::warning: return "warning";
    case LogLevel::error: return "error";
  }
  return "?";
}

Logger::Logger() {
  sink_ = [](LogLevel level, std::string_view m) {
    if (level >= LogLevel::warning)
      std::fprintf(stderr, "orrery: %s: %.*s\n", to_string(level), static_cast<int>(m.size()),
                   m.data());
  };
}

void Logger::set_sink(Sink sink) { sink_ = std::move(sink); }
void Logger::set_fatal_handler(FatalHandler handler) { fatal_ = std::move(handler); }

void Logger::log(LogLevel level, std::string_view message) const {
  if (level < min_level_ || !sink_) return;
  sink_(level, message);
}

void Logger::fatal(std::string_view message) const {
  if (fatal_) fatal_(message);
  else if (sink_) sink_(LogLevel::error, message);
  throw ContractError(std::string(message));
}

}  // namespace orrery
