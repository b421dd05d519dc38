#include "graph/tensor.hpp"

#include <sstream>
#include <stdexcept>

namespace longstream::graph {

Shape::Shape(std::initializer_list<int64_t> d) {
  if (d.size() > 4) throw std::invalid_argument("tensors have at most 4 dims");
  rank = static_cast<int>(d.size());
  size_t i = 0;
  for (int64_t v : d) dims[i++] = v;
}

int64_t Shape::numel() const {
  int64_t n = 1;
  for (int i = 0; i < rank; ++i) n *= dims[static_cast<size_t>(i)];
  return n;
}

int64_t Shape::row_elements() const {
  int64_t n = 1;
  for (int i = 1; i < rank; ++i) n *= dims[static_cast<size_t>(i)];
  return n;
}

bool Shape::operator==(const Shape& o) const {
  if (rank != o.rank) return false;
  for (int i = 0; i < rank; ++i)
    if (dims[static_cast<size_t>(i)] != o.dims[static_cast<size_t>(i)]) return false;
  return true;
}

std::string Shape::str() const {
  std::ostringstream out;
  out << "[";
  for (int i = 0; i < rank; ++i) out << (i ? ", " : "") << dims[static_cast<size_t>(i)];
  out << "]";
  return out.str();
}

Tensor Tensor::rows(int64_t begin, int64_t count) const {
  if (begin < 0 || count < 0 || begin + count > shape[0])
    throw std::out_of_range("rows(" + std::to_string(begin) + ", " + std::to_string(count) + ") of " + shape.str());
  Tensor t = *this;
  t.offset += static_cast<uint64_t>(begin * shape.row_elements()) * element_size(dtype);
  t.shape[0] = count;
  return t;
}

Tensor Tensor::reshape(Shape s) const {
  if (s.numel() != numel()) throw std::invalid_argument("reshape " + shape.str() + " -> " + s.str());
  Tensor t = *this;
  t.shape = s;
  return t;
}

}  // namespace longstream::graph
