#pragma once
// Structured log lines (logfmt) on stderr, one event per line:
//   ts=2026-12-13T07:40:00.123Z level=info component=compensation event=calibration_applied version=2
// Values with spaces, quotes or '=' are quoted. Thread-safe; lines are never interleaved.
#include <sstream>
#include <string>

namespace magtensor::dds {

enum class LogLevel { Debug = 0, Info = 1, Warn = 2, Error = 3 };

// Process-wide settings, set once at start-up by the component.
void setLogComponent(const std::string& name);
void setLogLevel(LogLevel minimum);
LogLevel parseLogLevel(const std::string& text);  // "debug", "info", "warn", "error"; throws

class LogLine {
 public:
  LogLine(LogLevel level, const std::string& event);
  LogLine(LogLine&&) = default;
  ~LogLine();  // writes the line
  template <class T>
  LogLine& kv(const std::string& key, const T& value) {
    if (!enabled_) return *this;  // a debug line below the level costs no formatting
    std::ostringstream s;
    s.precision(12);
    s << value;
    return field(key, s.str());
  }
  LogLine& kv(const std::string& key, const std::string& value) { return field(key, value); }
  LogLine& kv(const std::string& key, const char* value) { return field(key, value); }
  LogLine& kv(const std::string& key, bool value) { return field(key, value ? "true" : "false"); }

 private:
  LogLine& field(const std::string& key, const std::string& value);
  bool enabled_;
  std::string text_;
};

inline LogLine debugLog(const std::string& event) { return LogLine(LogLevel::Debug, event); }
inline LogLine infoLog(const std::string& event) { return LogLine(LogLevel::Info, event); }
inline LogLine warnLog(const std::string& event) { return LogLine(LogLevel::Warn, event); }
inline LogLine errorLog(const std::string& event) { return LogLine(LogLevel::Error, event); }

// Quotes a logfmt value when needed (exposed for tests).
std::string logfmtValue(const std::string& value);

}  // namespace magtensor::dds
