#pragma once
// Logging and fatal-error reporting through callbacks the host sets. No globals:
// each Engine owns a Logger.
#include <functional>
#include <string>
#include <string_view>

namespace orrery {

enum class LogLevel { debug, info, warning, error };

const char* to_string(LogLevel level);

class Logger {
 public:
  using Sink = std::function<void(LogLevel, std::string_view message)>;
  using FatalHandler = std::function<void(std::string_view message)>;

  Logger();  // default sink: warnings and errors to stderr
  void set_sink(Sink sink);
  void set_fatal_handler(FatalHandler handler);
  void set_min_level(LogLevel level) { min_level_ = level; }

  void log(LogLevel level, std::string_view message) const;
  void debug(std::string_view m) const { log(LogLevel::debug, m); }
  void info(std::string_view m) const { log(LogLevel::info, m); }
  void warning(std::string_view m) const { log(LogLevel::warning, m); }
  void error(std::string_view m) const { log(LogLevel::error, m); }
  // Reports an unrecoverable error to the host's handler, then throws ContractError
  // (the default handler only logs). Never returns.
  [[noreturn]] void fatal(std::string_view message) const;

 private:
  Sink sink_;
  FatalHandler fatal_;
  LogLevel min_level_ = LogLevel::info;
};

}  // namespace orrery
