// lucent's exception types. The library reports every failure by throwing one of these;
// it never prints to stdout and never calls exit().
#pragma once
#include "lucent/export.hpp"
#include <stdexcept>
#include <string>

LUCENT_API_BEGIN
namespace lucent {

/// Base of every error lucent throws.
class Error : public std::runtime_error {
 public:
  explicit Error(const std::string& what) : std::runtime_error(what) {}
};

/// A failing OpenCL call: `call()` is the API function (or launch name), `code()` the CL status.
class ClError : public Error {
 public:
  ClError(std::string call, int code, const std::string& detail = {});
  const std::string& call() const noexcept { return call_; }
  int code() const noexcept { return code_; }

 private:
  std::string call_;
  int code_;
};

/// A kernel program that failed to compile; `log()` is the compiler's full build log.
class BuildError : public Error {
 public:
  BuildError(std::string program, std::string log);
  const std::string& program() const noexcept { return program_; }
  const std::string& log() const noexcept { return log_; }

 private:
  std::string program_, log_;
};

/// Bad user input (a file, an option): `file()` and `where()` name the file and the place in it.
class InputError : public Error {
 public:
  InputError(std::string file, std::string where, const std::string& message);
  const std::string& file() const noexcept { return file_; }
  const std::string& where() const noexcept { return where_; }

 private:
  std::string file_, where_;
};

/// Name of an OpenCL status code ("CL_OUT_OF_RESOURCES"), or "CL_UNKNOWN_ERROR(<code>)".
std::string cl_error_name(int code);

}  // namespace lucent
LUCENT_API_END
