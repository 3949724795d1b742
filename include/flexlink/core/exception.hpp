/// \file
/// Exception types of flexlink. Every setup-path check throws one of these with a message
/// that names the offending parameter and its value.
#pragma once

#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>

namespace flexlink {

/// Base class of every exception thrown by flexlink.
class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// A physical or numerical parameter is out of its valid range (setup path).
class InvalidParameter : public Error {
 public:
  using Error::Error;
};

/// A vector or matrix argument has the wrong dimensions.
class DimensionMismatch : public Error {
 public:
  using Error::Error;
};

/// A numerical procedure (root finding, time integration) failed.
class NumericalFailure : public Error {
 public:
  using Error::Error;
};

namespace detail {

inline std::string formatValue(double value) {
  std::ostringstream out;
  out.precision(17);
  out << value;
  return out.str();
}

/// Throws InvalidParameter unless `value` is finite and > 0.
inline void requirePositive(const std::string& name, double value) {
  if (!std::isfinite(value) || !(value > 0.0)) {
    throw InvalidParameter(name + " must be finite and positive, got " + formatValue(value));
  }
}

/// Throws InvalidParameter unless `value` is finite and >= 0.
inline void requireNonNegative(const std::string& name, double value) {
  if (!std::isfinite(value) || value < 0.0) {
    throw InvalidParameter(name + " must be finite and non-negative, got " + formatValue(value));
  }
}

/// Throws InvalidParameter unless `value` is finite.
inline void requireFinite(const std::string& name, double value) {
  if (!std::isfinite(value)) {
    throw InvalidParameter(name + " must be finite, got " + formatValue(value));
  }
}

/// Throws DimensionMismatch unless `actual == expected`.
inline void requireSize(const std::string& name, long actual, long expected) {
  if (actual != expected) {
    throw DimensionMismatch(name + " has size " + std::to_string(actual) + ", expected " +
                            std::to_string(expected));
  }
}

}  // namespace detail
}  // namespace flexlink
