#include "tests/host/fuzz_seeds.hpp"

#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <map>
#include <stdexcept>

#include <unistd.h>

#include "engine/stream/checkpoint_file.hpp"
#include "engine/weights/model_config.hpp"
#include "engine/weights/safetensors.hpp"
#include "tests/host/convert_test_archive.hpp"

namespace longstream::testing {

namespace {

// Raw pickle opcodes (protocol 2-4), as torch.save and the plain-data parts of a
// training checkpoint write them.
class Pickle {
 public:
  Pickle& op(uint8_t c) { out_ += static_cast<char>(c); return *this; }
  Pickle& le(uint64_t v, int n) {
    for (int i = 0; i < n; ++i) out_ += static_cast<char>((v >> (8 * i)) & 0xff);
    return *this;
  }
  Pickle& bytes(const std::string& s) { out_ += s; return *this; }

  Pickle& proto(int v) { return op(0x80).op(static_cast<uint8_t>(v)); }
  Pickle& frame(uint64_t n) { return op(0x95).le(n, 8); }
  Pickle& stop() { return op('.'); }
  Pickle& mark() { return op('('); }
  Pickle& pop() { return op('0'); }
  Pickle& pop_mark() { return op('1'); }
  Pickle& dup() { return op('2'); }
  Pickle& none() { return op('N'); }
  Pickle& boolean(bool v) { return op(v ? 0x88 : 0x89); }
  Pickle& binint(int32_t v) { return op('J').le(static_cast<uint32_t>(v), 4); }
  Pickle& binint1(uint8_t v) { return op('K').op(v); }
  Pickle& binint2(uint16_t v) { return op('M').le(v, 2); }
  Pickle& long1(const std::string& le_bytes) { return op(0x8a).le(le_bytes.size(), 1).bytes(le_bytes); }
  Pickle& long4(const std::string& le_bytes) { return op(0x8b).le(le_bytes.size(), 4).bytes(le_bytes); }
  Pickle& binfloat(double v) {
    uint64_t bits = 0;
    std::memcpy(&bits, &v, 8);
    op('G');
    for (int i = 7; i >= 0; --i) out_ += static_cast<char>((bits >> (8 * i)) & 0xff);
    return *this;
  }
  Pickle& unicode(const std::string& s) { return op('X').le(s.size(), 4).bytes(s); }
  Pickle& short_unicode(const std::string& s) { return op(0x8c).le(s.size(), 1).bytes(s); }
  Pickle& unicode8(const std::string& s) { return op(0x8d).le(s.size(), 8).bytes(s); }
  Pickle& binstring(const std::string& s) { return op('T').le(s.size(), 4).bytes(s); }
  Pickle& short_binstring(const std::string& s) { return op('U').le(s.size(), 1).bytes(s); }
  Pickle& binbytes(const std::string& s) { return op('B').le(s.size(), 4).bytes(s); }
  Pickle& short_binbytes(const std::string& s) { return op('C').le(s.size(), 1).bytes(s); }
  Pickle& binbytes8(const std::string& s) { return op(0x8e).le(s.size(), 8).bytes(s); }
  Pickle& empty_list() { return op(']'); }
  Pickle& append() { return op('a'); }
  Pickle& appends() { return op('e'); }
  Pickle& list() { return op('l'); }
  Pickle& empty_tuple() { return op(')'); }
  Pickle& tuple() { return op('t'); }
  Pickle& tuple1() { return op(0x85); }
  Pickle& tuple2() { return op(0x86); }
  Pickle& tuple3() { return op(0x87); }
  Pickle& empty_dict() { return op('}'); }
  Pickle& dict() { return op('d'); }
  Pickle& setitem() { return op('s'); }
  Pickle& setitems() { return op('u'); }
  Pickle& binget(uint8_t i) { return op('h').op(i); }
  Pickle& long_binget(uint32_t i) { return op('j').le(i, 4); }
  Pickle& binput(uint8_t i) { return op('q').op(i); }
  Pickle& long_binput(uint32_t i) { return op('r').le(i, 4); }
  Pickle& memoize() { return op(0x94); }
  Pickle& global(const std::string& module, const std::string& name) { return op('c').bytes(module + "\n" + name + "\n"); }
  Pickle& stack_global(const std::string& module, const std::string& name) {
    return short_unicode(module).short_unicode(name).op(0x93);
  }
  Pickle& reduce() { return op('R'); }
  Pickle& newobj() { return op(0x81); }
  Pickle& build() { return op('b'); }
  Pickle& binpersid() { return op('Q'); }

  // A small non-negative integer the way pickle writes it.
  Pickle& integer(int64_t v) {
    if (v >= 0 && v < 256) return binint1(static_cast<uint8_t>(v));
    if (v >= 0 && v < 65536) return binint2(static_cast<uint16_t>(v));
    return binint(static_cast<int32_t>(v));
  }
  Pickle& int_tuple(const std::vector<int64_t>& values) {
    if (values.empty()) return empty_tuple();
    if (values.size() <= 3) {
      for (int64_t v : values) integer(v);
      return values.size() == 1 ? tuple1() : values.size() == 2 ? tuple2() : tuple3();
    }
    mark();
    for (int64_t v : values) integer(v);
    return tuple();
  }

  const std::string& str() const { return out_; }

 private:
  std::string out_;
};

// torch.save's layout of one tensor, with the globals and storage type memoised the
// first time and fetched with BINGET afterwards (as the golden checkpoints do).
class TensorPickler {
 public:
  explicit TensorPickler(Pickle& p, uint32_t first_memo) : p_(p), next_(first_memo) {}

  struct Storage {
    std::string type = "FloatStorage";  // torch.<type>
    std::string key;
    int64_t numel = 0;
    std::string location = "cpu";
  };

  // _rebuild_tensor_v2(persistent storage, offset, size, stride, requires_grad, OrderedDict())
  void tensor(const Storage& s, int64_t offset, const std::vector<int64_t>& shape, const std::vector<int64_t>& strides,
              const char* rebuild = "_rebuild_tensor_v2") {
    memo_global("torch._utils", rebuild);
    p_.mark();
    p_.mark();
    memo_string("storage");
    memo_global("torch", s.type);
    p_.unicode(s.key);
    memo_string(s.location);
    p_.integer(s.numel).tuple();
    p_.binpersid();
    p_.integer(offset).int_tuple(shape).int_tuple(strides);
    if (std::string(rebuild) == "_rebuild_tensor_v2") {
      p_.boolean(false);
      memo_global("collections", "OrderedDict");
      p_.empty_tuple().reduce();
    }
    p_.tuple().reduce();
  }
  // A memoised global: GLOBAL + BINPUT the first time, BINGET afterwards.
  void memo_global(const std::string& module, const std::string& name) {
    const std::string key = "g:" + module + "." + name;
    if (!fetch(key)) {
      p_.global(module, name);
      put(key);
    }
  }
  void memo_string(const std::string& s) {
    if (!fetch("s:" + s)) {
      p_.unicode(s);
      put("s:" + s);
    }
  }

 private:
  bool fetch(const std::string& key) {
    auto it = memo_.find(key);
    if (it == memo_.end()) return false;
    if (it->second < 256) p_.binget(static_cast<uint8_t>(it->second));
    else p_.long_binget(it->second);
    return true;
  }
  void put(const std::string& key) {
    memo_[key] = next_;
    if (next_ < 256) p_.binput(static_cast<uint8_t>(next_));
    else p_.long_binput(next_);
    ++next_;
  }

  Pickle& p_;
  uint32_t next_;
  std::map<std::string, uint32_t> memo_;
};

template <typename T>
std::string raw_bytes(std::vector<T> values) {
  std::string out(values.size() * sizeof(T), '\0');
  if (!values.empty()) std::memcpy(out.data(), values.data(), out.size());
  return out;
}

std::string floats(int64_t n, float start = 0.5f) {
  std::vector<float> v(static_cast<size_t>(n));
  for (int64_t i = 0; i < n; ++i) v[static_cast<size_t>(i)] = start + 0.25f * static_cast<float>(i);
  return float_bytes(v);
}

struct Checkpoint {
  std::string name;  // seed file stem
  std::string pickle;
  std::vector<std::pair<std::string, std::string>> storages;
  bool zip64 = false;
  bool byteorder = false;
};

std::string archive(const Checkpoint& c) {
  const std::string root = c.name;
  if (!c.byteorder) return build_checkpoint(root, c.pickle, c.storages, c.zip64);
  std::vector<ZipInput> entries{{root + "/data.pkl", c.pickle}, {root + "/byteorder", "little"}};
  for (const auto& [key, data] : c.storages) entries.push_back({root + "/data/" + key, data});
  entries.push_back({root + "/version", "3\n"});
  return build_zip(entries, c.zip64);
}

// Every opcode the unpickler accepts, in one valid document (protocol 4 framing):
// a top-level dict with a tensor (STACK_GLOBAL rebuild, GLOBAL storage type) and
// plain-data values built with each remaining opcode.
Checkpoint every_opcode() {
  Pickle p;
  p.proto(4).frame(0);
  p.empty_dict().memoize();  // memo 0: the root
  // "w": a 2x3 float tensor.
  p.short_unicode("w");
  p.stack_global("torch._utils", "_rebuild_tensor_v2").memoize();  // memo 1
  p.mark();
  p.mark().unicode("storage").global("torch", "FloatStorage").binput(2).short_unicode("0").short_unicode("cpu").binint1(6);
  p.tuple().binpersid();
  p.binint1(0).binint1(2).binint1(3).tuple2().binint1(3).binint1(1).tuple2();
  p.boolean(false).global("collections", "OrderedDict").long_binput(3).empty_tuple().reduce();
  p.tuple().reduce().setitem();
  // "ints": MARK ... LIST of the number opcodes.
  p.short_binstring("ints");
  p.mark().binint(-5).binint2(1000).long1(std::string("\x00\x80", 2)).long4(std::string(9, '\x01'));
  p.boolean(true).none().binfloat(0.5).list().setitem();
  // "strings": EMPTY_LIST, DUP/POP, APPEND, APPENDS of the string and bytes opcodes.
  p.binstring("strings").empty_list().dup().pop();
  p.unicode8("u8").append();
  p.mark().binbytes("bytes").short_binbytes("b").binbytes8("b8").appends().setitem();
  // "tuples": ((1,), (1, 2, 3), ()).
  p.short_unicode("tuples").binint1(1).tuple1().binint1(1).binint1(2).binint1(3).tuple3().empty_tuple().tuple3();
  p.setitem();
  // "dict": MARK k v k v DICT (the second value fetched from the memo).
  p.short_unicode("dict").mark().short_unicode("a").binint1(1).short_unicode("b").binget(2).dict().setitem();
  // Discarded values: POP_MARK.
  p.mark().binint1(9).binint1(9).pop_mark();
  // "args": NEWOBJ of a class, then BUILD with its __dict__.
  p.short_unicode("args").global("argparse", "Namespace").empty_tuple().newobj();
  p.empty_dict().short_unicode("lr").binfloat(0.001).setitem().build().setitem();
  // "ordered": OrderedDict([("k", 1)]) through the memoised global (LONG_BINGET).
  p.short_unicode("ordered").long_binget(3).empty_list().short_unicode("k").binint1(1).tuple2().append().tuple1();
  p.reduce().setitem();
  // SETITEMS with a plain-data constructor.
  p.mark().short_unicode("epoch").binint1(3).short_unicode("tags");
  p.global("builtins", "set").empty_list().tuple1().reduce().setitems();
  p.binget(0).pop().stop();
  return {"every_opcode", p.str(), {{"0", floats(6)}}};
}

// One tensor per storage type the converter reads, the other rebuild functions and
// torch.Size, plus every plain-data constructor kept as an opaque object.
Checkpoint every_storage_type() {
  Pickle p;
  TensorPickler t(p, 2);
  p.proto(2).empty_dict().binput(0);
  p.unicode("state_dict");
  t.memo_global("collections", "OrderedDict");
  p.empty_tuple().reduce().binput(1);
  struct Type { const char* storage; std::string bytes; };
  const std::vector<Type> types = {
      {"DoubleStorage", raw_bytes<double>({1.5, -2.0, 3.25})},
      {"FloatStorage", raw_bytes<float>({1.5f, -2.0f, 3.25f})},
      {"HalfStorage", raw_bytes<uint16_t>({0x3c00, 0xc000, 0x7bff})},
      {"BFloat16Storage", raw_bytes<uint16_t>({0x3f80, 0xc000, 0x7f7f})},
      {"LongStorage", raw_bytes<int64_t>({1, -2, 1ll << 40})},
      {"IntStorage", raw_bytes<int32_t>({1, -2, 70000})},
      {"ShortStorage", raw_bytes<int16_t>({1, -2, 300})},
      {"CharStorage", raw_bytes<int8_t>({1, -2, 100})},
      {"ByteStorage", raw_bytes<uint8_t>({1, 2, 255})},
      {"BoolStorage", raw_bytes<uint8_t>({1, 0, 1})},
  };
  Checkpoint c{"every_storage_type", "", {}};
  p.mark();
  for (size_t i = 0; i < types.size(); ++i) {
    const std::string key = std::to_string(i);
    p.unicode(types[i].storage);
    t.tensor({types[i].storage, key, 3, i % 2 ? "cpu" : "cuda:0"}, 0, {3}, {1});
    c.storages.push_back({key, types[i].bytes});
  }
  // torch._utils._rebuild_tensor (no requires_grad / hooks).
  p.unicode("v1");
  t.tensor({"FloatStorage", "10", 4}, 1, {3}, {1}, "_rebuild_tensor");
  c.storages.push_back({"10", floats(4)});
  // nn.Parameter: _rebuild_parameter(tensor, requires_grad, hooks), and _with_state.
  for (const char* fn : {"_rebuild_parameter", "_rebuild_parameter_with_state"}) {
    const std::string key = fn == std::string("_rebuild_parameter") ? "11" : "12";
    p.unicode(std::string("param") + key);
    t.memo_global("torch._utils", fn);
    p.mark();
    t.tensor({"FloatStorage", key, 2}, 0, {2}, {1});
    p.boolean(true);
    t.memo_global("collections", "OrderedDict");
    p.empty_tuple().reduce();
    if (key == "12") p.empty_dict();
    p.tuple().reduce();
    c.storages.push_back({key, floats(2)});
  }
  p.unicode("size").global("torch", "Size").binint1(2).binint1(3).tuple2().tuple1().reduce();
  p.setitems().setitem();
  // "meta": every plain-data constructor the unpickler records without calling.
  p.unicode("meta").empty_list();
  p.mark();
  for (const char* name :
       {"_codecs.encode", "builtins.set", "builtins.frozenset", "builtins.complex", "builtins.slice",
        "builtins.bytearray", "copyreg._reconstructor", "numpy.core.multiarray.scalar",
        "numpy.core.multiarray._reconstruct", "numpy._core.multiarray.scalar", "numpy._core.multiarray._reconstruct",
        "numpy.dtype", "torch.device", "datetime.datetime", "datetime.date", "datetime.timedelta", "pathlib.PosixPath",
        "pathlib.WindowsPath"}) {
    const std::string full = name;
    const size_t dot = full.rfind('.');
    p.global(full.substr(0, dot), full.substr(dot + 1)).short_binbytes("x").tuple1().reduce();
  }
  p.appends().setitem().stop();
  c.pickle = p.str();
  return c;
}

// The storage cases of ../shared/golden/checkpoints/tiny_model_key.pt at toy size: a
// training checkpoint {"model": OrderedDict, "epoch", "step", "args" (argparse
// Namespace), "optimizer", "best_metric", "note"} whose state dict shares one storage
// between two tensors (the second at an offset), has a transposed (non-contiguous)
// weight, a broadcast (stride 0) view, a permuted 3-D view at an offset, a scalar and
// an empty tensor.
Checkpoint model_key_shared_storage() {
  Pickle p;
  TensorPickler t(p, 2);
  p.proto(2).empty_dict().binput(0).mark();
  p.unicode("model");
  t.memo_global("collections", "OrderedDict");
  p.empty_tuple().reduce().binput(1).mark();
  const TensorPickler::Storage shared{"FloatStorage", "0", 20};
  p.unicode("blocks.0.attn.qkv.weight");
  t.tensor(shared, 0, {3, 4}, {4, 1});
  p.unicode("blocks.0.attn.proj.weight");
  t.tensor(shared, 12, {2, 4}, {4, 1});
  p.unicode("blocks.0.mlp.fc1.weight");
  t.tensor({"FloatStorage", "1", 6}, 0, {3, 2}, {1, 3});
  p.unicode("blocks.0.expanded");
  t.tensor({"FloatStorage", "2", 3}, 0, {2, 3}, {0, 1});
  p.unicode("blocks.0.permuted");
  t.tensor({"FloatStorage", "3", 24}, 1, {2, 3, 2}, {1, 8, 4});
  p.unicode("scale_token");
  t.tensor({"FloatStorage", "4", 1}, 0, {}, {});
  p.unicode("empty");
  t.tensor({"FloatStorage", "5", 0}, 0, {0, 4}, {4, 1});
  p.setitems();
  p.unicode("epoch").binint1(7);
  p.unicode("step").binint2(1200);
  p.unicode("args").global("argparse", "Namespace").empty_tuple().newobj().empty_dict().mark();
  p.unicode("lr").binfloat(1e-4).unicode("window").binint1(4).unicode("name").unicode("tiny").setitems().build();
  p.unicode("optimizer").empty_dict().mark().unicode("state").empty_dict().unicode("param_groups").empty_list();
  p.empty_dict().unicode("lr").binfloat(1e-4).setitem().unicode("params").empty_list().mark().binint1(0).binint1(1);
  p.appends().setitem().append().setitems();
  p.unicode("best_metric").binfloat(0.125);
  p.unicode("note").none();
  p.setitems().stop();
  return {"model_key_shared_storage",
          p.str(),
          {{"0", floats(20)}, {"1", floats(6)}, {"2", floats(3)}, {"3", floats(24)}, {"4", floats(1)}, {"5", ""}}};
}

// ../shared/golden/checkpoints/tiny_state_dict_sampler_prefix.pt: {"state_dict":
// OrderedDict} whose keys carry the "sampler." prefix (stripped once per key).
Checkpoint state_dict_sampler_prefix() {
  Pickle p;
  TensorPickler t(p, 2);
  p.proto(2).empty_dict().binput(0).unicode("state_dict");
  t.memo_global("collections", "OrderedDict");
  p.empty_tuple().reduce().binput(1).mark();
  p.unicode("sampler.longstream.scale_token");
  t.tensor({"FloatStorage", "0", 4}, 0, {1, 1, 4}, {4, 4, 1});
  p.unicode("sampler.longstream.head.sampler.bias");
  t.tensor({"FloatStorage", "1", 2}, 0, {2}, {1});
  p.setitems().setitem().stop();
  return {"state_dict_sampler_prefix", p.str(), {{"0", floats(4)}, {"1", floats(2)}}};
}

// ../shared/golden/checkpoints/tiny_bare.pt: the state dict itself at the top level,
// written as ZIP64 (as the >4 GiB released checkpoint is) with a byteorder entry.
Checkpoint bare_zip64() {
  Pickle p;
  TensorPickler t(p, 1);
  p.proto(2);
  t.memo_global("collections", "OrderedDict");
  p.empty_tuple().reduce().mark();
  p.unicode("longstream.camera_token");
  t.tensor({"HalfStorage", "0", 8}, 0, {1, 2, 4}, {8, 4, 1});
  p.unicode("longstream.camera_token_norm");
  t.tensor({"HalfStorage", "0", 8}, 4, {4}, {1});
  p.setitems().stop();
  Checkpoint c{"bare_zip64", p.str(), {{"0", raw_bytes<uint16_t>({0x3c00, 0x4000, 0x4200, 0x4400, 0xbc00, 0, 0x3800, 0x7bff})}}};
  c.zip64 = true;
  c.byteorder = true;
  return c;
}

std::string safetensors_every_dtype() {
  namespace fs = std::filesystem;
  weights::SafetensorsWriter w;
  auto add = [&](const char* name, weights::DType dtype, std::vector<int64_t> shape, const std::string& bytes) {
    w.add(name, dtype, std::move(shape), bytes.data(), bytes.size());
  };
  using weights::DType;
  add("f64", DType::F64, {2}, raw_bytes<double>({1.5, -2.0}));
  add("f32", DType::F32, {2, 2}, raw_bytes<float>({1.5f, -2.0f, 0.0f, 4.0f}));
  add("f16", DType::F16, {1, 2}, raw_bytes<uint16_t>({0x3c00, 0x7c00}));
  add("bf16", DType::BF16, {2}, raw_bytes<uint16_t>({0x3f80, 0xff80}));
  add("i64", DType::I64, {1}, raw_bytes<int64_t>({-3}));
  add("i32", DType::I32, {1}, raw_bytes<int32_t>({70000}));
  add("i16", DType::I16, {1}, raw_bytes<int16_t>({-300}));
  add("i8", DType::I8, {2}, raw_bytes<int8_t>({-1, 1}));
  add("u8", DType::U8, {2}, raw_bytes<uint8_t>({0, 255}));
  add("bool", DType::BOOL, {2}, raw_bytes<uint8_t>({0, 1}));
  add("scalar", DType::F32, {}, raw_bytes<float>({2.5f}));
  add("empty", DType::F32, {0, 3}, "");
  w.set_metadata("format", "pt");
  w.set_metadata("note", "fuzz seed");
  const fs::path path = fs::temp_directory_path() / ("longstream_fuzz_seed_" + std::to_string(::getpid()) + ".safetensors");
  w.write(path.string(), true);
  std::string bytes = read_file(path.string());
  fs::remove(path);
  return bytes;
}

std::string config_with_provenance() {
  weights::ModelConfig c = weights::ModelConfig::released();
  c.case_name = "fuzz seed";
  c.num_frames = 20;
  c.weight_seed = 7;
  c.weight_init_json = R"({"kind":"normal","std":0.02,"layers":[1,2.5,null,true,"x"]})";
  c.num_parameters = 123456;
  c.vit_block = "NestedTensorBlock";
  c.vit_pos_embed_interpolation = "bicubic";
  c.rope_positions = "2d grid";
  c.pose_encoding = "absT_quaR_FoV";
  c.dpt_upsample = "bilinear";
  return c.to_json();
}

// `longstream eval` ground truth, prefixed with the eval_inputs fuzzer's reader byte.
std::vector<FuzzSeed> eval_input_seeds() {
  auto seed = [](const char* name, char kind, const std::string& file) {
    return FuzzSeed{"eval_inputs", name, std::string(1, kind) + file};
  };
  std::string ply_double =
      "ply\nformat binary_little_endian 1.0\ncomment fuzz seed\nelement vertex 2\nproperty double x\n"
      "property double y\nproperty double z\nproperty float confidence\nend_header\n";
  ply_double += raw_bytes<double>({0.5, -1.0, 2.0}) + raw_bytes<float>({0.9f}) + raw_bytes<double>({1e3, 0, -2.5}) +
                raw_bytes<float>({0.1f});
  std::string ply_colour =
      "ply\nformat binary_little_endian 1.0\r\nelement vertex 2\r\nproperty float x\r\nproperty float y\r\n"
      "property float z\r\nproperty uchar red\r\nproperty uchar green\r\nproperty uchar blue\r\nend_header\n";
  ply_colour += raw_bytes<float>({1, 2, 3}) + "\x01\x02\x03" + raw_bytes<float>({-1, 0.5f, 4}) + std::string("\xff\x80\x00", 3);
  std::string npy_v1 = "{'descr': '<f4', 'fortran_order': False, 'shape': (2, 3), }";
  npy_v1 = std::string("\x93NUMPY\x01\x00", 8) + static_cast<char>(npy_v1.size() + 1) + '\0' + npy_v1 + "\n";
  npy_v1 += raw_bytes<float>({1, 2, 3, 4, 5, 6});
  std::string npy_v2 = "{'descr': '<f8', 'fortran_order': False, 'shape': (3,), }";
  npy_v2 = std::string("\x93NUMPY\x02\x00", 8) + static_cast<char>(npy_v2.size() + 1) + std::string(3, '\0') +
           npy_v2 + "\n" + raw_bytes<double>({1.5, -2, 1e10});
  std::string npy_depth = "{'descr': '<f4', 'fortran_order': False, 'shape': (3, 4), }";
  npy_depth = std::string("\x93NUMPY\x01\x00", 8) + static_cast<char>(npy_depth.size() + 1) + '\0' + npy_depth + "\n";
  npy_depth += raw_bytes<float>({100, 120, 1.5f, 1.25f, 2, 0, -1, 4.5f, NAN, INFINITY, 3, 2.5f});
  return {
      seed("w2c_indexed.txt", 0,
           "# i r00 r01 r02 r10 r11 r12 r20 r21 r22 t0 t1 t2\n0 1 0 0 0 1 0 0 0 1 0 0 0\n\n"
           "4 0 -1 0 1 0 0 0 0 1 +0.5 -1e-3 2\r\n"),
      seed("w2c_rows.txt", 0, "1,0,0,0.1, 0,1,0,0.2, 0,0,1,0.3\n"),
      seed("kitti.txt", 1, "1 0 0 0 0 1 0 0 0 0 1 0\n0.99 -0.1 0 1.5 0.1 0.99 0 -2 0 0 1 3e2\n"),
      seed("tum.txt", 2, "# timestamp tx ty tz qx qy qz qw\n1403636579.76 0 0 0 0 0 0 1\n1403636579.81 1 2 3 0.5 0.5 0.5 0.5\n"),
      seed("cloud_double.ply", 3, ply_double),
      seed("cloud_colour.ply", 3, ply_colour),
      seed("points_v1.npy", 4, npy_v1),
      seed("points_v2.npy", 4, npy_v2),
      // GT 7x9 at model size 1 + 31 * 4 = 125, patch 14, delta 1.25, mask on; a 3x4 prediction.
      seed("dataset_depth_grid.npy", 5, std::string("\x06\x08\x1f\x0d\x10\x03\x05\x26", 8) + npy_depth),
  };
}

}  // namespace

namespace {

// A session checkpoint's container with sections shaped like a streaming session's.
std::string checkpoint_sections() {
  stream::CheckpointFile file;
  stream::ByteWriter counters, rings;
  counters.put<int64_t>(3);
  file.add("counters", counters.take());
  file.add("schedule", std::string(8, '\2'));
  const float rows[4] = {0.5f, -1.0f, 2.0f, 0.0f};
  rings.put_array(rows, 4);
  file.add("pose_rings", rings.take());
  file.add("empty", "");
  return stream::encode_checkpoint(file);
}

}  // namespace

std::vector<FuzzSeed> generated_fuzz_seeds() {
  std::vector<FuzzSeed> seeds;
  for (const Checkpoint& c :
       {every_opcode(), every_storage_type(), model_key_shared_storage(), state_dict_sampler_prefix(), bare_zip64()}) {
    seeds.push_back({"torch_checkpoint", c.name + ".pt", archive(c)});
    seeds.push_back({"torch_pickle", c.name + ".pkl", c.pickle});
  }
  seeds.push_back({"safetensors_header", "every_dtype.safetensors", safetensors_every_dtype()});
  seeds.push_back({"model_config", "released.json", weights::ModelConfig::released().to_json()});
  seeds.push_back({"model_config", "with_provenance.json", config_with_provenance()});
  for (FuzzSeed& s : eval_input_seeds()) seeds.push_back(std::move(s));
  seeds.push_back({"checkpoint_file", "session_sections.ckpt", checkpoint_sections()});
  return seeds;
}

namespace {

// Argument layout of each accepted opcode: fixed byte count, or a length prefix of
// `prefix` bytes followed by that many bytes, or (GLOBAL) two newline-terminated lines.
struct OpArg {
  int fixed = 0;
  int prefix = 0;
  bool lines = false;
};

const std::map<unsigned char, OpArg>& opcode_args() {
  static const std::map<unsigned char, OpArg> ops = {
      {0x80, {1}},  {0x95, {8}},  {'.', {}},    {'(', {}},      {'0', {}},    {'1', {}},    {'2', {}},
      {'N', {}},    {0x88, {}},   {0x89, {}},   {'J', {4}},     {'K', {1}},   {'M', {2}},   {0x8a, {0, 1}},
      {0x8b, {0, 4}}, {'G', {8}}, {'X', {0, 4}}, {0x8c, {0, 1}}, {0x8d, {0, 8}}, {'T', {0, 4}}, {'U', {0, 1}},
      {'B', {0, 4}}, {'C', {0, 1}}, {0x8e, {0, 8}}, {']', {}},   {'a', {}},    {'e', {}},    {'l', {}},
      {')', {}},    {'t', {}},    {0x85, {}},   {0x86, {}},     {0x87, {}},   {'}', {}},    {'d', {}},
      {'s', {}},    {'u', {}},    {'h', {1}},   {'j', {4}},     {'q', {1}},   {'r', {4}},   {0x94, {}},
      {'c', {0, 0, true}}, {0x93, {}}, {'R', {}}, {0x81, {}},   {'b', {}},    {'Q', {}},
  };
  return ops;
}

}  // namespace

std::vector<unsigned char> accepted_pickle_opcodes() {
  std::vector<unsigned char> out;
  for (const auto& [op, arg] : opcode_args()) out.push_back(op);
  return out;
}

std::vector<unsigned char> pickle_opcodes_used(const std::string& pickle) {
  std::vector<bool> seen(256, false);
  size_t pos = 0;
  auto need = [&](uint64_t n) {
    if (n > pickle.size() - pos) throw std::runtime_error("pickle ends inside an opcode argument");
  };
  while (pos < pickle.size()) {
    const unsigned char op = static_cast<unsigned char>(pickle[pos++]);
    auto it = opcode_args().find(op);
    if (it == opcode_args().end()) throw std::runtime_error("unknown opcode " + std::to_string(op));
    seen[op] = true;
    const OpArg& a = it->second;
    if (a.lines) {
      for (int i = 0; i < 2; ++i) {
        const size_t nl = pickle.find('\n', pos);
        if (nl == std::string::npos) throw std::runtime_error("GLOBAL without newline");
        pos = nl + 1;
      }
    } else if (a.prefix) {
      need(static_cast<uint64_t>(a.prefix));
      uint64_t n = 0;
      for (int i = a.prefix - 1; i >= 0; --i) n = (n << 8) | static_cast<unsigned char>(pickle[pos + static_cast<size_t>(i)]);
      pos += static_cast<size_t>(a.prefix);
      need(n);
      pos += static_cast<size_t>(n);
    } else {
      need(static_cast<uint64_t>(a.fixed));
      pos += static_cast<size_t>(a.fixed);
    }
    if (op == '.') break;
  }
  std::vector<unsigned char> out;
  for (int op = 0; op < 256; ++op)
    if (seen[static_cast<size_t>(op)]) out.push_back(static_cast<unsigned char>(op));
  return out;
}

}  // namespace longstream::testing
