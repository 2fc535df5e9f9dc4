// Bad input from outside (a file, a key, an option): the message names the file and line or the option, and
// the program exits 2 with it. Internal failures use other exception types and exit 1.
#pragma once

#include <stdexcept>
#include <string>

namespace noisevo::io {

class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// "file:line: what" (line is 1-based; 0 leaves it out).
std::string Where(const std::string& file, int line, const std::string& what);

// Parses a whole field as a double (locale-independent; "nan" and "inf" are accepted and left to the caller).
bool ParseDouble(std::string_view text, double* value);

// Drops a UTF-8 byte-order mark from the start of a CSV header: it is not part of the first column's name.
void StripUtf8Bom(std::string* header);

}  // namespace noisevo::io
