#pragma once

// ApiError: a request the server refuses, with the HTTP status and the body's error code
// (docs/design.md, "HTTP API": {"error":{"code":"...","message":"..."}}; codes in
// docs/http.md). Validation throws it; the router turns it into the response, so that no
// exception leaves a handler.

#include <stdexcept>
#include <string>

namespace spherelet::server {

class ApiError : public std::runtime_error {
 public:
  ApiError(unsigned status, std::string code, const std::string& message)
      : std::runtime_error(message), status_(status), code_(std::move(code)) {}

  unsigned status() const { return status_; }
  const std::string& code() const { return code_; }

 private:
  unsigned status_;
  std::string code_;
};

// 400 with `code` (bad_parameter, unknown_parameter, missing_parameter, bad_name, ...).
inline ApiError bad_request(std::string code, const std::string& message) {
  return ApiError(400, std::move(code), message);
}

}  // namespace spherelet::server
