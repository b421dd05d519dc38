#!/usr/bin/env bash
# Packs an OpenCV-free build (-DLONGSTREAM_WITH_OPENCV=OFF) into one folder that runs on a
# bare x86-64 Linux host with only a GPU driver: the executables (libstdc++ linked in,
# LONGSTREAM_STATIC_LIBSTDCXX), every shared library they need beyond a base glibc
# system (the Vulkan loader) in lib/, found through RPATH $ORIGIN/lib, the Khronos
# validation layer (gzip-compressed; check.sh unpacks it), the golden files the device
# tests and `verify` read, and the device check scripts. See docs/performance.md,
# "Device check".
#
#   benchmarks/device/bundle.sh --build build-bundle --output out/device-bundle
#
# Options: --golden DIR (default: the build's LONGSTREAM_GOLDEN_DIR), --max-mib N (size
# target, default 56: the carry limit is 64 MiB), --no-layer, --force (replace a non-empty output folder).
# Needs: bash, coreutils, ldd, patchelf, strip, gzip, python3 (for the manifest).
set -euo pipefail

usage() {
  sed -n '2,/^set -euo/p' "$0" | sed '$d' | sed 's/^# \{0,1\}//' >&2
  exit 2
}
die() {
  echo "bundle.sh: error: $*" >&2
  exit 1
}

BUILD="" OUTPUT="" GOLDEN="" MAX_MIB=56 LAYER=1 FORCE=0
while [ $# -gt 0 ]; do
  case "$1" in
    --build) BUILD="${2:?--build needs a folder}"; shift 2 ;;
    --output) OUTPUT="${2:?--output needs a folder}"; shift 2 ;;
    --golden) GOLDEN="${2:?--golden needs a folder}"; shift 2 ;;
    --max-mib) MAX_MIB="${2:?--max-mib needs a number}"; shift 2 ;;
    --no-layer) LAYER=0; shift ;;
    --force) FORCE=1; shift ;;
    -h|--help) usage ;;
    *) echo "bundle.sh: unknown option '$1'" >&2; usage ;;
  esac
done
[ -n "$BUILD" ] && [ -n "$OUTPUT" ] || usage
[ -f "$BUILD/CMakeCache.txt" ] || die "--build $BUILD: not a CMake build folder (no CMakeCache.txt)"
BUILD="$(cd "$BUILD" && pwd)"
SOURCE="$(cd "$(dirname "$0")/../.." && pwd)"
for tool in ldd patchelf strip gzip python3; do
  command -v "$tool" >/dev/null || die "needs '$tool' (Debian: apt-get install patchelf binutils gzip python3)"
done

# (No "| head" or early-exiting readers under pipefail: the writer's SIGPIPE would fail the pipeline.)
cache_value() { sed -n "s/^$1:[A-Z]*=//p" "$BUILD/CMakeCache.txt" | sed -n 1p; }
if [ "$(cache_value LONGSTREAM_WITH_OPENCV)" != "OFF" ]; then
  die "$BUILD is configured with LONGSTREAM_WITH_OPENCV=$(cache_value LONGSTREAM_WITH_OPENCV); the bundle needs an" \
      "OpenCV-free build: cmake -S $SOURCE -B build-bundle -G Ninja -DCMAKE_BUILD_TYPE=Release" \
      "-DLONGSTREAM_WITH_OPENCV=OFF && cmake --build build-bundle --target device-bundle"
fi
[ -n "$GOLDEN" ] || GOLDEN="$(cache_value LONGSTREAM_GOLDEN_DIR)"
[ -d "$GOLDEN" ] || die "golden folder '$GOLDEN' not found (--golden DIR)"

# name in the bundle : path in the build
EXECUTABLES=(
  "longstream:cli/longstream"
  "longstream-bench:benchmarks/longstream-bench"
  "longstream-op-perf:benchmarks/longstream-op-perf"
  "runtime_tests:tests/runtime_tests"
  "op_tests:tests/op_tests"
  "model_tests:tests/model_tests"
)
# What the device test suites (tests/model) and `verify` read; nothing else of the golden set.
GOLDEN_FILES=(tiny_weights.safetensors tiny_io.safetensors)
for entry in "${EXECUTABLES[@]}"; do
  [ -x "$BUILD/${entry#*:}" ] || die "$BUILD/${entry#*:} is missing: cmake --build $BUILD --target device-bundle"
done
for f in "${GOLDEN_FILES[@]}"; do [ -f "$GOLDEN/$f" ] || die "golden file $GOLDEN/$f is missing"; done

# The output folder: fresh, and never a tracked part of a git worktree (the golden files
# must not be committed).
if [ -e "$OUTPUT" ] && [ -n "$(ls -A "$OUTPUT" 2>/dev/null)" ]; then
  [ "$FORCE" = 1 ] || die "--output $OUTPUT exists and is not empty (--force replaces it)"
  [ -f "$OUTPUT/MANIFEST.json" ] || die "--output $OUTPUT does not look like a bundle; refusing to delete it"
  rm -rf "$OUTPUT"
fi
created=0
[ -d "$OUTPUT" ] || created=1
mkdir -p "$OUTPUT"
OUTPUT="$(cd "$OUTPUT" && pwd)"
if top="$(git -C "$OUTPUT" rev-parse --show-toplevel 2>/dev/null)" && ! git -C "$top" check-ignore -q "$OUTPUT"; then
  [ "$created" = 1 ] && rmdir "$OUTPUT"
  die "--output $OUTPUT is inside the git worktree $top and not ignored by git; use an ignored folder (e.g. out/...)"
fi
mkdir -p "$OUTPUT/lib" "$OUTPUT/golden"

# Libraries every glibc system has (libgcc_s too: glibc itself loads it to unwind threads);
# everything else the executables load is bundled.
is_base_library() {
  case "$1" in
    linux-vdso.so.*|ld-linux*.so.*|libc.so.*|libm.so.*|libdl.so.*|libpthread.so.*|librt.so.*|libresolv.so.*|libutil.so.*|libmvec.so.*|libgcc_s.so.1) return 0 ;;
    *) return 1 ;;
  esac
}

copy_dependencies() {  # ELF file: copies its non-base libraries (resolved by ldd) into lib/
  local line name path
  while read -r line; do
    case "$line" in
      *"not found"*) die "$1: ldd cannot resolve: $line" ;;
      *"=> "/*)
        name="${line%% =>*}"
        path="${line#*=> }"
        path="${path%% (*}"
        is_base_library "$name" && continue
        if [ ! -e "$OUTPUT/lib/$name" ]; then
          cp -L "$path" "$OUTPUT/lib/$name"
          chmod u+w "$OUTPUT/lib/$name"
          patchelf --set-rpath '$ORIGIN' "$OUTPUT/lib/$name"
        fi ;;
    esac
  done < <(ldd "$1")
}

for entry in "${EXECUTABLES[@]}"; do
  name="${entry%%:*}"
  src="$BUILD/${entry#*:}"
  deps="$(ldd "$src")"
  if grep -qi opencv <<< "$deps"; then die "$src links OpenCV; rebuild it with -DLONGSTREAM_WITH_OPENCV=OFF"; fi
  if grep -q 'libstdc++' <<< "$deps"; then
    echo "bundle.sh: warning: $src links libstdc++ dynamically: the bundle then carries the build machine's," \
         "which needs its glibc on the host (-DLONGSTREAM_STATIC_LIBSTDCXX=ON avoids that)" >&2
  fi
  cp "$src" "$OUTPUT/$name"
  strip --strip-unneeded "$OUTPUT/$name"
  patchelf --set-rpath '$ORIGIN/lib' "$OUTPUT/$name"
  copy_dependencies "$src"
done
[ -e "$OUTPUT/lib/libvulkan.so.1" ] || die "the executables do not link libvulkan.so.1 (unexpected)"

# The validation layer, compressed (22 MB as a .so, 6.4 MiB gzipped): check.sh unpacks it
# into its output folder and points VK_LAYER_PATH there. It is a C++ library and takes
# libstdc++ (GLIBCXX_3.4.30, GCC 12) from the host; where that fails to load, check.sh runs
# the device tests without it and says so.
LAYER_NOTE="not bundled (--no-layer)"
if [ "$LAYER" = 1 ]; then
  manifest=""
  for d in /usr/share/vulkan/explicit_layer.d /etc/vulkan/explicit_layer.d /usr/local/share/vulkan/explicit_layer.d; do
    [ -f "$d/VkLayer_khronos_validation.json" ] && { manifest="$d/VkLayer_khronos_validation.json"; break; }
  done
  [ -n "$manifest" ] || die "no Khronos validation layer found (Debian: apt-get install vulkan-validationlayers; or --no-layer)"
  layer_so="$(python3 -c 'import json,sys; print(json.load(open(sys.argv[1]))["layer"]["library_path"])' "$manifest")"
  case "$layer_so" in
    /*) ;;
    */*) layer_so="$(dirname "$manifest")/$layer_so" ;;
    *) layer_so="$(ldconfig -p 2>/dev/null | awk -v n="$layer_so" '$1 == n && !found {print $NF; found = 1}' || true)"
       [ -n "$layer_so" ] || layer_so="/usr/lib/x86_64-linux-gnu/libVkLayer_khronos_validation.so" ;;
  esac
  [ -f "$layer_so" ] || die "validation layer library $layer_so not found"
  mkdir -p "$OUTPUT/layer"
  gzip -9 -c "$layer_so" > "$OUTPUT/layer/libVkLayer_khronos_validation.so.gz"
  python3 - "$manifest" "$OUTPUT/layer/VkLayer_khronos_validation.json" <<'PY'
import json, sys
m = json.load(open(sys.argv[1]))
m["layer"]["library_path"] = "./libVkLayer_khronos_validation.so"  # next to the manifest once unpacked
json.dump(m, open(sys.argv[2], "w"), indent=2)
PY
  LAYER_NOTE="$(basename "$layer_so") from $layer_so, gzip -9"
fi

for f in "${GOLDEN_FILES[@]}"; do cp "$GOLDEN/$f" "$OUTPUT/golden/$f"; done
cp "$SOURCE/benchmarks/device/check.sh" "$SOURCE/benchmarks/device/summarize.py" "$SOURCE/benchmarks/compare_official.py" "$OUTPUT/"
chmod +x "$OUTPUT/check.sh" "$OUTPUT/compare_official.py"

# Every executable must resolve every non-base library inside the bundle.
for entry in "${EXECUTABLES[@]}"; do
  exe="$OUTPUT/${entry%%:*}"
  while read -r line; do
    case "$line" in
      *"not found"*) die "$exe: $line" ;;
      *"=> "/*)
        name="${line%% =>*}"
        path="${line#*=> }"
        path="${path%% (*}"
        is_base_library "$name" && continue
        case "$path" in "$OUTPUT/lib/"*) ;; *) die "$exe resolves $name outside the bundle ($path)" ;; esac ;;
    esac
  done < <(env -u LD_LIBRARY_PATH ldd "$exe")
done

# The newest glibc symbol version anything in the bundle needs: the host must have at least that.
elf_files=()
for f in "$OUTPUT"/* "$OUTPUT"/lib/*; do [ -f "$f" ] && [ "$(head -c4 "$f" | tail -c3)" = ELF ] && elf_files+=("$f"); done
[ "$LAYER" = 1 ] && elf_files+=("$layer_so")  # compressed in the bundle: look at the original
glibc_needed="$(for f in "${elf_files[@]}"; do objdump -T "$f" 2>/dev/null; done | grep -o 'GLIBC_[0-9][0-9.]*' |
  sed 's/GLIBC_//' | sort -V | tail -n1)"

# Whether the build compiled the KHR cooperative-matrix kernels (cmake/KhrShaderCompiler.cmake).
khr_kernels=false
grep -q 'kKhrModulesBuilt = true' "$BUILD/shaders/generated/shaders/shader_interface.hpp" 2>/dev/null && khr_kernels=true
[ "$khr_kernels" = true ] || echo "bundle.sh: note: $BUILD has no KHR cooperative-matrix kernels (no glslang >= 13" \
  "configured: -DLONGSTREAM_GLSLANG_KHR); the device check can run coopmat=nv only" >&2
commit="$(git -C "$SOURCE" rev-parse --short HEAD 2>/dev/null || echo unknown)"
dirty="$(git -C "$SOURCE" status --porcelain --untracked-files=no 2>/dev/null || true)"
python3 - "$OUTPUT" "$MAX_MIB" "$commit${dirty:+ (with uncommitted changes)}" "$glibc_needed" "$LAYER_NOTE" "$BUILD" "$khr_kernels" <<'PY'
import json, os, subprocess, sys
out, max_mib, commit, glibc, layer_note, build = sys.argv[1], float(sys.argv[2]), sys.argv[3], sys.argv[4], sys.argv[5], sys.argv[6]
khr_kernels = sys.argv[7] == "true"
files, groups = {}, {}
for root, _, names in os.walk(out):
    for n in names:
        p = os.path.join(root, n)
        rel = os.path.relpath(p, out)
        if rel == "MANIFEST.json":
            continue
        files[rel] = os.path.getsize(p)
        group = rel.split("/")[0] if "/" in rel else ("scripts" if n.endswith((".sh", ".py")) else "executables")
        groups[group] = groups.get(group, 0) + files[rel]
def origin(rel):
    if not rel.startswith("lib/"):
        return None
    try:
        real = subprocess.run(["sh", "-c", f"ldconfig -p | awk '$1==\"{os.path.basename(rel)}\" {{print $NF; exit}}'"],
                              capture_output=True, text=True).stdout.strip()
        pkg = subprocess.run(["dpkg", "-S", os.path.realpath(real)], capture_output=True, text=True).stdout.split(":")[0]
        ver = subprocess.run(["dpkg-query", "-W", "-f=${Version}", pkg], capture_output=True, text=True).stdout if pkg else ""
        return f"{pkg} {ver}".strip() or None
    except OSError:
        return None
total = sum(files.values())
manifest = {"source_commit": commit, "build": build, "glibc_needed": glibc,
            "host_needs": f"x86-64 Linux, glibc >= {glibc}, libgcc_s.so.1, a Vulkan ICD of the GPU driver; "
                          "the validation layer also needs libstdc++.so.6 with GLIBCXX_3.4.30 (GCC 12)",
            "validation_layer": layer_note, "khr_kernels": khr_kernels,
            "total_bytes": total, "total_mib": round(total / 2**20, 2), "max_mib": max_mib,
            "groups_mib": {k: round(v / 2**20, 2) for k, v in sorted(groups.items())},
            "files": {}}
for k, v in sorted(files.items()):
    package = origin(k)
    manifest["files"][k] = {"bytes": v, **({"package": package} if package else {})}
json.dump(manifest, open(os.path.join(out, "MANIFEST.json"), "w"), indent=2)
print(f"bundle: {out}: {total / 2**20:.1f} MiB (target {max_mib:g} MiB), glibc >= {glibc} on the host")
for k, v in sorted(groups.items()):
    print(f"  {k:12} {v / 2**20:7.2f} MiB")
if total > max_mib * 2**20:
    print(f"bundle.sh: error: the bundle is {total / 2**20:.1f} MiB, over the {max_mib:g} MiB target", file=sys.stderr)
    sys.exit(1)
PY
