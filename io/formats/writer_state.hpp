#pragma once
// The writers' checkpoint records (SequenceWriter::save and the files it owns, the
// frame-times file, the results stream): little-endian binary values on a stream, each
// record opened by a four-letter tag so a state read into the wrong writer (or a
// truncated one) is one clear error instead of garbage.
//
//   StateOut out(stream);  out.tag("POSE");  out.put<uint64_t>(length);  out.vec(values);
//   StateIn in(stream);    in.tag("POSE");   auto length = in.get<uint64_t>();
#include <cstdint>
#include <cstring>
#include <istream>
#include <ostream>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

namespace longstream::io {

class StateOut {
 public:
  explicit StateOut(std::ostream& out) : out_(out) {}
  void tag(const char (&name)[5]) { out_.write(name, 4); }
  template <typename T>
  void put(const T& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    out_.write(reinterpret_cast<const char*>(&v), sizeof(T));  // the host is little-endian
  }
  template <typename T>
  void vec(const std::vector<T>& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    put<uint64_t>(v.size());
    out_.write(reinterpret_cast<const char*>(v.data()), std::streamsize(v.size() * sizeof(T)));
  }
  void str(const std::string& s) {
    put<uint64_t>(s.size());
    out_.write(s.data(), std::streamsize(s.size()));
  }

 private:
  std::ostream& out_;
};

class StateIn {
 public:
  explicit StateIn(std::istream& in) : in_(in) {}
  void tag(const char (&name)[5]) {
    char got[4];
    read(got, 4);
    if (std::memcmp(got, name, 4) != 0)
      throw std::runtime_error(std::string("writer state: expected the ") + name + " record");
  }
  template <typename T>
  T get() {
    static_assert(std::is_trivially_copyable_v<T>);
    T v;
    read(reinterpret_cast<char*>(&v), sizeof(T));
    return v;
  }
  template <typename T>
  std::vector<T> vec() {
    const uint64_t n = count(sizeof(T));
    std::vector<T> v(n);
    read(reinterpret_cast<char*>(v.data()), n * sizeof(T));
    return v;
  }
  std::string str() {
    std::string s(count(1), '\0');
    read(s.data(), s.size());
    return s;
  }

 private:
  // A length that the rest of the stream cannot hold is an error before any allocation.
  uint64_t count(size_t element) {
    const uint64_t n = get<uint64_t>();
    const auto here = in_.tellg();
    if (here >= 0) {
      in_.seekg(0, std::ios::end);
      const auto end = in_.tellg();
      in_.seekg(here);
      if (end >= here && n > uint64_t(end - here) / (element ? element : 1))
        throw std::runtime_error("writer state: truncated");
    }
    return n;
  }
  void read(char* p, size_t n) {
    if (!in_.read(p, std::streamsize(n))) throw std::runtime_error("writer state: truncated");
  }
  std::istream& in_;
};

}  // namespace longstream::io
