#include "engine/convert/unpickler.hpp"

#include <bit>
#include <cstring>
#include <unordered_map>
#include <unordered_set>

namespace longstream::convert {

namespace {

using Type = PyValue::Type;
using weights::DType;

// Constructors of plain data that checkpoints may carry outside the state dict. They
// are recorded as opaque objects, never called.
const std::unordered_set<std::string>& opaque_data_constructors() {
  static const std::unordered_set<std::string> names = {
      "_codecs.encode",
      "builtins.set",
      "builtins.frozenset",
      "builtins.complex",
      "builtins.slice",
      "builtins.bytearray",
      "copyreg._reconstructor",
      "numpy.core.multiarray.scalar",
      "numpy.core.multiarray._reconstruct",
      "numpy._core.multiarray.scalar",
      "numpy._core.multiarray._reconstruct",
      "numpy.dtype",
      "torch.device",
      "datetime.datetime",
      "datetime.date",
      "datetime.timedelta",
      "pathlib.PosixPath",
      "pathlib.WindowsPath",
  };
  return names;
}

std::optional<DType> storage_dtype(const std::string& type_name) {
  static const std::unordered_map<std::string, DType> types = {
      {"torch.FloatStorage", DType::F32}, {"torch.DoubleStorage", DType::F64},
      {"torch.HalfStorage", DType::F16},  {"torch.BFloat16Storage", DType::BF16},
      {"torch.LongStorage", DType::I64},  {"torch.IntStorage", DType::I32},
      {"torch.ShortStorage", DType::I16}, {"torch.CharStorage", DType::I8},
      {"torch.ByteStorage", DType::U8},   {"torch.BoolStorage", DType::BOOL},
  };
  auto it = types.find(type_name);
  if (it == types.end()) return std::nullopt;
  return it->second;
}

std::string opcode_text(uint8_t op) {
  static const char* hex = "0123456789abcdef";
  std::string s = "0x";
  s += hex[op >> 4];
  s += hex[op & 15];
  if (op >= 0x20 && op < 0x7f) s += std::string(" ('") + static_cast<char>(op) + "')";
  return s;
}

class Unpickler {
 public:
  Unpickler(std::span<const uint8_t> bytes, const std::string& label, const StorageCheck& check)
      : bytes_(bytes), label_(label), check_(check) {}

  PickleDocument run();

 private:
  [[noreturn]] void fail(const std::string& problem) const {
    throw CheckpointError(label_ + ": pickle: " + problem + " at byte " + std::to_string(op_pos_));
  }

  // --- input ---
  const uint8_t* take(uint64_t n) {
    if (n > bytes_.size() - pos_) {
      op_pos_ = pos_;
      fail("data ends unexpectedly (truncated?)");
    }
    const uint8_t* p = bytes_.data() + pos_;
    pos_ += n;
    return p;
  }
  uint64_t le(int n) {
    const uint8_t* p = take(static_cast<uint64_t>(n));
    uint64_t v = 0;
    for (int i = n - 1; i >= 0; --i) v = (v << 8) | p[i];
    return v;
  }
  std::string line() {
    const uint8_t* start = bytes_.data() + pos_;
    const void* nl = std::memchr(start, '\n', bytes_.size() - pos_);
    if (!nl) fail("GLOBAL name is not terminated");
    size_t n = static_cast<const uint8_t*>(nl) - start;
    take(n + 1);
    return std::string(reinterpret_cast<const char*>(start), n);
  }

  // --- stack ---
  void push(PyValue* v) { stack_.push_back(v); }
  PyValue* pop() {
    if (stack_.size() <= floor()) fail("stack underflow");
    PyValue* v = stack_.back();
    stack_.pop_back();
    return v;
  }
  PyValue* top() {
    if (stack_.size() <= floor()) fail("stack underflow");
    return stack_.back();
  }
  size_t floor() const { return marks_.empty() ? 0 : marks_.back(); }
  std::vector<PyValue*> pop_mark() {
    if (marks_.empty()) fail("no MARK on the stack");
    size_t m = marks_.back();
    marks_.pop_back();
    std::vector<PyValue*> items(stack_.begin() + static_cast<std::ptrdiff_t>(m), stack_.end());
    stack_.resize(m);
    return items;
  }

  PyValue* make(Type t) { return doc_.make(t); }
  PyValue* make_int(int64_t v) {
    PyValue* p = make(Type::Int);
    p->integer = v;
    return p;
  }
  PyValue* make_string(Type t, uint64_t n) {
    PyValue* p = make(t);
    const uint8_t* data = take(n);
    p->text.assign(reinterpret_cast<const char*>(data), static_cast<size_t>(n));
    return p;
  }
  PyValue* make_tuple(std::vector<PyValue*> items) {
    PyValue* t = make(Type::Tuple);
    t->items = std::move(items);
    return t;
  }
  PyValue* make_long(uint64_t n);

  void memo_put(uint64_t index) { memo_[index] = top(); }
  PyValue* memo_get(uint64_t index) {
    auto it = memo_.find(index);
    if (it == memo_.end()) fail("memo entry " + std::to_string(index) + " is not defined");
    return it->second;
  }

  void append(PyValue* list, PyValue* item) {
    if (!list->is(Type::List)) fail("APPEND to a " + list->describe());
    list->items.push_back(item);
  }
  void set_item(PyValue* dict, PyValue* key, PyValue* value);

  PyValue* reduce(PyValue* callable, PyValue* args);
  PyValue* new_object(PyValue* cls, PyValue* args);
  void build(PyValue* obj, PyValue* state);
  PyValue* persistent_load(PyValue* pid);
  PyValue* rebuild_tensor(const std::vector<PyValue*>& args);
  PyValue* ordered_dict(const std::vector<PyValue*>& args);
  int64_t int_arg(const PyValue* v, const char* what);
  std::vector<int64_t> int_tuple(const PyValue* v, const char* what);

  std::span<const uint8_t> bytes_;
  const std::string& label_;
  const StorageCheck& check_;
  uint64_t pos_ = 0, op_pos_ = 0;
  PickleDocument doc_;
  std::vector<PyValue*> stack_;
  std::vector<size_t> marks_;
  std::unordered_map<uint64_t, PyValue*> memo_;
  std::unordered_map<const PyValue*, std::unordered_map<std::string, size_t>> dict_keys_;
  std::unordered_map<std::string, PyValue*> storages_;
};

PyValue* Unpickler::make_long(uint64_t n) {
  const uint8_t* p = take(n);
  if (n <= 8) {
    uint64_t v = 0;
    for (uint64_t i = n; i-- > 0;) v = (v << 8) | p[i];
    if (n > 0 && n < 8 && (p[n - 1] & 0x80)) v |= ~uint64_t{0} << (8 * n);  // sign-extend
    return make_int(static_cast<int64_t>(v));
  }
  PyValue* big = make(Type::BigInt);
  big->text.assign(reinterpret_cast<const char*>(p), static_cast<size_t>(n));
  return big;
}

void Unpickler::set_item(PyValue* dict, PyValue* key, PyValue* value) {
  if (!dict->is(Type::Dict)) fail("SETITEM on a " + dict->describe());
  if (key->is(Type::String)) {
    auto& keys = dict_keys_[dict];
    auto [it, inserted] = keys.emplace(key->text, dict->entries.size());
    if (!inserted) {  // Python semantics: the later value replaces the earlier one in place
      dict->entries[it->second].second = value;
      return;
    }
  }
  dict->entries.emplace_back(key, value);
}

int64_t Unpickler::int_arg(const PyValue* v, const char* what) {
  if (!v->is(Type::Int) || v->integer < 0) fail(std::string("tensor ") + what + " is not a non-negative integer");
  return v->integer;
}

std::vector<int64_t> Unpickler::int_tuple(const PyValue* v, const char* what) {
  if (!v->is(Type::Tuple) && !v->is(Type::List)) fail(std::string("tensor ") + what + " is not a tuple");
  std::vector<int64_t> out;
  for (const PyValue* item : v->items) out.push_back(int_arg(item, what));
  return out;
}

PyValue* Unpickler::rebuild_tensor(const std::vector<PyValue*>& args) {
  if (args.size() < 4) fail("_rebuild_tensor needs (storage, offset, size, stride)");
  if (!args[0]->is(Type::Storage)) fail("_rebuild_tensor's first argument is a " + args[0]->describe() + ", not a storage");
  TensorRef* t = doc_.make_tensor();
  t->storage = args[0]->storage;
  t->offset = static_cast<uint64_t>(int_arg(args[1], "offset"));
  t->shape = int_tuple(args[2], "size");
  t->strides = int_tuple(args[3], "stride");
  if (t->strides.size() != t->shape.size()) fail("tensor size and stride have different lengths");
  if (args.size() > 4 && args[4]->is(Type::Bool)) t->requires_grad = args[4]->boolean;

  // Highest element the view touches must lie inside the storage (overflow-safe).
  constexpr uint64_t kLimit = uint64_t{1} << 62;
  if (t->offset > kLimit) fail("tensor storage offset is too large");
  uint64_t numel = 1, last = t->offset;
  for (size_t i = 0; i < t->shape.size(); ++i) {
    const uint64_t d = static_cast<uint64_t>(t->shape[i]), s = static_cast<uint64_t>(t->strides[i]);
    if (d != 0 && numel > kLimit / d) fail("tensor is too large");
    numel *= d;
    if (d > 0 && s > 0 && (d - 1) > (kLimit - last) / s) fail("tensor strides are too large");
    if (d > 0) last += (d - 1) * s;
  }
  if (numel > 0 && last >= t->storage->numel)
    fail("tensor view (offset " + std::to_string(t->offset) + ") reaches element " + std::to_string(last) +
         " of storage '" + t->storage->key + "', which has " + std::to_string(t->storage->numel));
  PyValue* v = make(Type::Tensor);
  v->tensor = t;
  return v;
}

PyValue* Unpickler::ordered_dict(const std::vector<PyValue*>& args) {
  PyValue* d = make(Type::Dict);
  if (args.empty()) return d;
  if (args.size() != 1 || (!args[0]->is(Type::List) && !args[0]->is(Type::Tuple)))
    fail("OrderedDict arguments are not a list of pairs");
  for (PyValue* pair : args[0]->items) {
    if ((!pair->is(Type::Tuple) && !pair->is(Type::List)) || pair->items.size() != 2)
      fail("OrderedDict arguments are not a list of pairs");
    set_item(d, pair->items[0], pair->items[1]);
  }
  return d;
}

PyValue* Unpickler::reduce(PyValue* callable, PyValue* args) {
  if (!callable->is(Type::Global)) fail("REDUCE calls a " + callable->describe() + ", not a global");
  if (!args->is(Type::Tuple)) fail("REDUCE arguments are not a tuple");
  const std::string& name = callable->text;
  if (name == "collections.OrderedDict") return ordered_dict(args->items);
  if (name == "torch._utils._rebuild_tensor_v2" || name == "torch._utils._rebuild_tensor")
    return rebuild_tensor(args->items);
  if (name == "torch._utils._rebuild_parameter" || name == "torch._utils._rebuild_parameter_with_state") {
    if (args->items.empty() || !args->items[0]->is(Type::Tensor)) fail(name + " without a tensor");
    return args->items[0];  // a Parameter is its data for our purposes
  }
  if (name == "torch.Size") {
    if (args->items.size() != 1 || !args->items[0]->is(Type::Tuple)) fail("torch.Size without a tuple");
    return args->items[0];
  }
  if (opaque_data_constructors().count(name)) {
    PyValue* obj = make(Type::Object);
    obj->text = name;
    obj->items = args->items;
    return obj;
  }
  fail("refusing to call global '" + name + "': it is not in the allowed set (a checkpoint never needs it; "
       "a malicious one would use it to run code)");
}

PyValue* Unpickler::new_object(PyValue* cls, PyValue* args) {
  if (!cls->is(Type::Global)) fail("NEWOBJ on a " + cls->describe() + ", not a class");
  if (!args->is(Type::Tuple)) fail("NEWOBJ arguments are not a tuple");
  if (cls->text == "collections.OrderedDict") return ordered_dict(args->items);
  PyValue* obj = make(Type::Object);  // kept opaque: class name and arguments only
  obj->text = cls->text;
  obj->items = args->items;
  return obj;
}

void Unpickler::build(PyValue* obj, PyValue* state) {
  if (obj->is(Type::Object)) {
    obj->state = state;
    return;
  }
  if (obj->is(Type::Tensor) || obj->is(Type::Dict)) return;  // python attributes on a tensor/dict subclass: irrelevant
  fail("BUILD on a " + obj->describe());
}

PyValue* Unpickler::persistent_load(PyValue* pid) {
  if (!pid->is(Type::Tuple) || pid->items.size() != 5 || !pid->items[0]->is(Type::String) ||
      pid->items[0]->text != "storage")
    fail("persistent id is not ('storage', type, key, location, numel)");
  const PyValue* type = pid->items[1];
  const PyValue* key = pid->items[2];
  const PyValue* location = pid->items[3];
  const PyValue* numel = pid->items[4];
  if (!type->is(Type::Global) || !key->is(Type::String) || !location->is(Type::String) || !numel->is(Type::Int) ||
      numel->integer < 0)
    fail("persistent id is not ('storage', type, key, location, numel)");
  auto it = storages_.find(key->text);
  if (it != storages_.end()) {
    if (it->second->storage->type_name != type->text) fail("storage '" + key->text + "' is used with two types");
    return it->second;
  }
  StorageRef* s = doc_.make_storage();
  s->key = key->text;
  s->type_name = type->text;
  s->dtype = storage_dtype(type->text);
  s->numel = static_cast<uint64_t>(numel->integer);
  s->location = location->text;
  if (check_) check_(*s);
  PyValue* v = make(Type::Storage);
  v->storage = s;
  storages_.emplace(s->key, v);
  return v;
}

PickleDocument Unpickler::run() {
  while (true) {
    op_pos_ = pos_;
    const uint8_t op = *take(1);
    switch (op) {
      case 0x80: {  // PROTO
        const uint64_t proto = le(1);
        if (proto < 2 || proto > 5) fail("unsupported pickle protocol " + std::to_string(proto));
        break;
      }
      case 0x95: le(8); break;  // FRAME: length hint only
      case '.': {               // STOP
        if (!marks_.empty() || stack_.size() != 1) fail("STOP with " + std::to_string(stack_.size()) + " values on the stack");
        doc_.root = stack_.back();
        return std::move(doc_);
      }
      case '(': marks_.push_back(stack_.size()); break;           // MARK
      case '0': pop(); break;                                     // POP
      case '1': pop_mark(); break;                                // POP_MARK
      case '2': push(top()); break;                               // DUP
      case 'N': push(make(Type::None)); break;                    // NONE
      case 0x88:                                                  // NEWTRUE
      case 0x89: {                                                // NEWFALSE
        PyValue* b = make(Type::Bool);
        b->boolean = op == 0x88;
        push(b);
        break;
      }
      case 'J': push(make_int(static_cast<int32_t>(static_cast<uint32_t>(le(4))))); break;  // BININT
      case 'K': push(make_int(static_cast<int64_t>(le(1)))); break;                         // BININT1
      case 'M': push(make_int(static_cast<int64_t>(le(2)))); break;                         // BININT2
      case 0x8a: push(make_long(le(1))); break;                                             // LONG1
      case 0x8b: push(make_long(le(4))); break;                                             // LONG4
      case 'G': {                                                                           // BINFLOAT
        const uint8_t* p = take(8);
        uint64_t bits = 0;
        for (int i = 0; i < 8; ++i) bits = (bits << 8) | p[i];  // big-endian
        PyValue* f = make(Type::Float);
        f->number = std::bit_cast<double>(bits);
        push(f);
        break;
      }
      case 'X': push(make_string(Type::String, le(4))); break;    // BINUNICODE
      case 0x8c: push(make_string(Type::String, le(1))); break;   // SHORT_BINUNICODE
      case 0x8d: push(make_string(Type::String, le(8))); break;   // BINUNICODE8
      case 'T': {                                                 // BINSTRING (signed length)
        const int32_t n = static_cast<int32_t>(static_cast<uint32_t>(le(4)));
        if (n < 0) fail("negative string length");
        push(make_string(Type::String, static_cast<uint64_t>(n)));
        break;
      }
      case 'U': push(make_string(Type::String, le(1))); break;    // SHORT_BINSTRING
      case 'B': push(make_string(Type::Bytes, le(4))); break;     // BINBYTES
      case 'C': push(make_string(Type::Bytes, le(1))); break;     // SHORT_BINBYTES
      case 0x8e: push(make_string(Type::Bytes, le(8))); break;    // BINBYTES8
      case ']': push(make(Type::List)); break;                    // EMPTY_LIST
      case 'a': {                                                 // APPEND
        PyValue* item = pop();
        append(top(), item);
        break;
      }
      case 'e': {                                                 // APPENDS
        auto items = pop_mark();
        PyValue* list = top();
        for (PyValue* item : items) append(list, item);
        break;
      }
      case 'l': {                                                 // LIST
        PyValue* list = make(Type::List);
        list->items = pop_mark();
        push(list);
        break;
      }
      case ')': push(make(Type::Tuple)); break;                   // EMPTY_TUPLE
      case 't': push(make_tuple(pop_mark())); break;              // TUPLE
      case 0x85: {                                                // TUPLE1
        PyValue* a = pop();
        push(make_tuple({a}));
        break;
      }
      case 0x86: {                                                // TUPLE2
        PyValue* b = pop();
        PyValue* a = pop();
        push(make_tuple({a, b}));
        break;
      }
      case 0x87: {                                                // TUPLE3
        PyValue* c = pop();
        PyValue* b = pop();
        PyValue* a = pop();
        push(make_tuple({a, b, c}));
        break;
      }
      case '}': push(make(Type::Dict)); break;                    // EMPTY_DICT
      case 'd': {                                                 // DICT
        auto items = pop_mark();
        if (items.size() % 2) fail("DICT with an odd number of items");
        PyValue* d = make(Type::Dict);
        for (size_t i = 0; i < items.size(); i += 2) set_item(d, items[i], items[i + 1]);
        push(d);
        break;
      }
      case 's': {                                                 // SETITEM
        PyValue* value = pop();
        PyValue* key = pop();
        set_item(top(), key, value);
        break;
      }
      case 'u': {                                                 // SETITEMS
        auto items = pop_mark();
        if (items.size() % 2) fail("SETITEMS with an odd number of items");
        PyValue* d = top();
        for (size_t i = 0; i < items.size(); i += 2) set_item(d, items[i], items[i + 1]);
        break;
      }
      case 'h': push(memo_get(le(1))); break;                     // BINGET
      case 'j': push(memo_get(le(4))); break;                     // LONG_BINGET
      case 'q': memo_put(le(1)); break;                           // BINPUT
      case 'r': memo_put(le(4)); break;                           // LONG_BINPUT
      case 0x94: memo_put(memo_.size()); break;                   // MEMOIZE
      case 'c': {                                                 // GLOBAL
        std::string module = line();
        std::string name = line();
        PyValue* g = make(Type::Global);
        g->text = module + "." + name;
        push(g);
        break;
      }
      case 0x93: {                                                // STACK_GLOBAL
        PyValue* name = pop();
        PyValue* module = pop();
        if (!name->is(Type::String) || !module->is(Type::String)) fail("STACK_GLOBAL without strings");
        PyValue* g = make(Type::Global);
        g->text = module->text + "." + name->text;
        push(g);
        break;
      }
      case 'R': {                                                 // REDUCE
        PyValue* args = pop();
        PyValue* callable = pop();
        push(reduce(callable, args));
        break;
      }
      case 0x81: {                                                // NEWOBJ
        PyValue* args = pop();
        PyValue* cls = pop();
        push(new_object(cls, args));
        break;
      }
      case 'b': {                                                 // BUILD
        PyValue* state = pop();
        build(top(), state);
        break;
      }
      case 'Q': push(persistent_load(pop())); break;              // BINPERSID
      default:
        fail("unsupported opcode " + opcode_text(op));
    }
  }
}

}  // namespace

PickleDocument unpickle(std::span<const uint8_t> bytes, const std::string& label, const StorageCheck& check_storage) {
  return Unpickler(bytes, label, check_storage).run();
}

}  // namespace longstream::convert
