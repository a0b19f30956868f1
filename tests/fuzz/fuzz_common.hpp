#pragma once
// Shared by the libFuzzer harnesses (tests/fuzz/README.md): a private scratch
// folder per fuzzer process, writing the input to a file there, and the one
// rule every harness checks: a parser turns bad input into pfw::InputError
// and nothing else. Any other exception is a finding: it is printed (type and
// message) and the process aborts at the throw, so libFuzzer keeps the input
// as a crash and its report shows where the exception was thrown.
#include <cxxabi.h>
#include <stdlib.h>
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <fstream>
#include <string>
#include <typeinfo>

#include "common/input_error.hpp"

namespace pfw::fuzz {

// The process's scratch folder (made on first use, removed at exit).
inline const std::filesystem::path& scratch() {
  static const std::filesystem::path dir = [] {
    std::string tmpl = (std::filesystem::temp_directory_path() / "pfw_fuzz_XXXXXX").string();
    if (::mkdtemp(tmpl.data()) == nullptr) {
      std::perror("pfw fuzz: mkdtemp");
      std::abort();
    }
    std::atexit([] {
      std::error_code ec;
      std::filesystem::remove_all(scratch(), ec);
    });
    return std::filesystem::path(tmpl);
  }();
  return dir;
}

inline void write_bytes(const std::filesystem::path& file, const std::uint8_t* data, std::size_t size) {
  std::ofstream f(file, std::ios::binary | std::ios::trunc);
  f.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  f.close();
  if (!f) {
    std::fprintf(stderr, "pfw fuzz: cannot write %s\n", file.c_str());
    std::abort();
  }
}

inline void copy_into(const std::filesystem::path& from, const std::filesystem::path& to) {
  std::filesystem::create_directories(to.parent_path());
  std::filesystem::copy_file(from, to, std::filesystem::copy_options::overwrite_existing);
}

[[noreturn]] inline void finding(const char* what, const std::string& detail) {
  std::fprintf(stderr, "\n==pfw-fuzz== FINDING: %s: %s\n", what, detail.c_str());
  std::fflush(stderr);
  std::abort();
}

// An exception that no handler takes ends in std::terminate while its throw
// is still on the stack (the unwinder finds no catch, so nothing unwinds):
// this handler names it and aborts there, and libFuzzer's crash report then
// shows the frames of the throw itself.
[[noreturn]] inline void on_terminate() {
  std::string what = "std::terminate without an active exception";
  if (const std::exception_ptr e = std::current_exception()) {
    try {
      std::rethrow_exception(e);
    } catch (const std::exception& ex) {
      int status = 0;
      char* type = abi::__cxa_demangle(typeid(ex).name(), nullptr, nullptr, &status);
      what = std::string(status == 0 && type ? type : typeid(ex).name()) + ": " + ex.what();
      std::free(type);
    } catch (...) {
      what = "an exception not derived from std::exception";
    }
  }
  finding("an exception other than pfw::InputError escaped the parser", what);
}

inline const bool kTerminateHandlerSet = (std::set_terminate(on_terminate), true);

// Runs fn: pfw::InputError is the documented refusal of bad input and is
// caught; anything else escapes (no handler up to libFuzzer's main), which
// ends in on_terminate above: a finding, with the throw's stack.
template <class F>
void expect_input_error_only(F&& fn) {
  try {
    fn();
  } catch (const pfw::InputError&) {
  }
}

}  // namespace pfw::fuzz
