#!/usr/bin/env bash
# ctest Package.InstallsInChroot (label package): builds the Debian package from the build
# tree (cpack, into a temporary folder), installs it with apt in a minimal Debian 12 chroot
# (debootstrap --variant=minbase bookworm) and runs what a new user would there: the devices
# (lavapipe), the example, a tiny --random-weights run, `import longstream`, the man pages
# and the bash completion. Prints the figures of the install (packages, MB, seconds).
#
#   install_in_chroot.sh BUILD_DIR
#
# Needs root and debootstrap (and network to deb.debian.org); without them it is skipped
# (exit 77), except under CI=true, where that fails. The finished chroot is kept as a tar in
# $LONGSTREAM_CHROOT_CACHE when set (never elsewhere), so that a later run skips debootstrap.
# Everything that mounts runs in a private mount namespace (unshare): nothing stays mounted,
# even if the test is killed.
set -euo pipefail

build_dir=$(realpath "${1:?usage: install_in_chroot.sh BUILD_DIR}")
suite=bookworm
mirror=http://deb.debian.org/debian

skip() {
  if [ "${CI:-}" = true ]; then
    echo "package test: $1 (CI=true: a failure, not a skip)" >&2
    exit 1
  fi
  echo "package test: skipped: $1"
  exit 77
}
[ "$(id -u)" -eq 0 ] || skip "needs root (debootstrap, chroot, mount)"
command -v debootstrap >/dev/null || skip "needs debootstrap (Debian: debootstrap)"
for tool in cpack unshare chroot tar; do
  command -v "$tool" >/dev/null || { echo "package test: $tool missing" >&2; exit 1; }
done

# Into a private mount namespace: the chroot's mounts end with this process, however it ends.
if [ -z "${LONGSTREAM_PACKAGE_TEST_NAMESPACE:-}" ]; then
  LONGSTREAM_PACKAGE_TEST_NAMESPACE=1 exec unshare --mount --propagation private -- bash "$0" "$@"
fi

work=$(mktemp -d "${TMPDIR:-/tmp}/longstream-package-test.XXXXXX")
root="$work/root"
cleanup() {
  for mount_point in "$root/sys" "$root/proc"; do
    if mountpoint -q "$mount_point" 2>/dev/null; then umount -l "$mount_point"; fi
  done
  # --one-file-system: never into anything still mounted below the chroot.
  rm -rf --one-file-system "$work"
}
trap cleanup EXIT
trap 'exit 130' INT
trap 'exit 143' TERM

seconds_since() { echo $(($(date +%s) - $1)); }
started=$(date +%s)

# --- The package, from the build tree
cpack -G DEB --config "$build_dir/CPackConfig.cmake" -B "$work/package" >"$work/cpack.log" 2>&1 ||
  { cat "$work/cpack.log" >&2; echo "package test: cpack failed" >&2; exit 1; }
debs=("$work"/package/longstream-vk_*_*.deb)
[ -f "${debs[0]}" ] || { echo "package test: cpack made no longstream-vk_*.deb" >&2; exit 1; }
deb=${debs[0]}
deb_name=$(basename "$deb")
echo "package: $deb_name, $(($(stat -c %s "$deb") / 1024)) KiB ($(seconds_since "$started") s)"
dpkg-deb --field "$deb" Depends Recommends

# --- The chroot: from the cached tar, else debootstrap (then cached)
cache_dir=${LONGSTREAM_CHROOT_CACHE:-}
tarball="$cache_dir/debian-$suite-minbase.tar"
mkdir -p "$root"
step=$(date +%s)
if [ -n "$cache_dir" ] && [ -f "$tarball" ]; then
  tar -xf "$tarball" -C "$root"
  echo "chroot: unpacked $tarball ($(seconds_since "$step") s)"
else
  debootstrap --variant=minbase "$suite" "$root" "$mirror" >"$work/debootstrap.log" 2>&1 ||
    { tail -30 "$work/debootstrap.log" >&2; echo "package test: debootstrap failed" >&2; exit 1; }
  # As a Debian 12 machine is set up: the point releases' and the security updates.
  cat >"$root/etc/apt/sources.list" <<EOF
deb $mirror $suite main
deb $mirror $suite-updates main
deb http://deb.debian.org/debian-security $suite-security main
EOF
  cached=""
  if [ -n "$cache_dir" ]; then
    mkdir -p "$cache_dir"
    tar -cf "$tarball.partial" -C "$root" . && mv "$tarball.partial" "$tarball"
    cached=", cached as $tarball"
  fi
  echo "chroot: debootstrap --variant=minbase $suite$cached ($(seconds_since "$step") s)"
fi
mount -t proc proc "$root/proc"
mount -t sysfs sysfs "$root/sys"
cp /etc/resolv.conf "$root/etc/resolv.conf"
cp "$deb" "$root/tmp/"

# in_chroot COMMAND: runs a bash command in the chroot with a clean environment.
in_chroot() {
  chroot "$root" /usr/bin/env -i PATH=/usr/local/sbin:/usr/local/bin:/usr/sbin:/usr/bin:/sbin:/bin HOME=/root \
    LANG=C.UTF-8 DEBIAN_FRONTEND=noninteractive bash -c "$1"
}
failed() {
  echo "package test: $1" >&2
  exit 1
}

# --- The install, as README's "Install" says, and its figures
in_chroot "apt-get update -qq" || failed "apt-get update failed"
# For comparison, the install without recommends (the driver named instead), simulated:
# apt-get -s lists the packages, apt-cache their sizes (apt's MB: 10^6 bytes).
in_chroot "apt-get install -s --no-install-recommends /tmp/$deb_name mesa-vulkan-drivers" >"$work/lean.log" 2>&1 ||
  { tail -20 "$work/lean.log" >&2; failed "apt-get install -s --no-install-recommends failed"; }
lean=$(sed -nE 's/^Inst ([^ ]+) \(([^ ]+) .*/\1=\2/p' "$work/lean.log" | grep -v '^longstream-vk=' | tr '\n' ' ')
lean_sizes=$(in_chroot "apt-cache show --no-all-versions $lean" |
  awk '/^Size:/ { s += $2 } /^Installed-Size:/ { i += $2 } END { printf "%.0f MB downloaded, %.0f MB installed", s / 1e6, i * 1024 / 1e6 }')
echo "lean install (simulated): apt-get install --no-install-recommends ./$deb_name mesa-vulkan-drivers:" \
  "$(($(wc -w <<<"$lean") + 1)) packages newly installed, about $lean_sizes (besides the package)"
step=$(date +%s)
in_chroot "apt-get install -y /tmp/$deb_name" >"$work/apt.log" 2>&1 ||
  { tail -40 "$work/apt.log" >&2; failed "apt-get install ./$deb_name failed"; }
install_s=$(seconds_since "$step")
newly=$(sed -nE 's/^[0-9]+ upgraded, ([0-9]+) newly installed.*/\1/p' "$work/apt.log")
download=$(sed -nE 's/^Need to get (.*) of archives\./\1/p' "$work/apt.log")
disk=$(sed -nE 's/^After this operation, (.*) of additional disk space will be used\./\1/p' "$work/apt.log")
echo "install figures: apt-get install ./$deb_name on Debian 12 minbase: ${newly:-?} packages" \
  "newly installed, ${download:-?} downloaded, ${disk:-?} installed, ${install_s} s"

# --- What a new user runs, each asserted. Without the validation layer (the chroot has
# none, as a user's machine): this checks the install, the same binaries run validated in
# cli_tests, and cold pipelines under the layer take minutes on 2 shared cores.
# check NAME COMMAND: runs COMMAND in the chroot, which must succeed.
check() {
  local name=$1 out
  step=$(date +%s)
  if ! out=$(in_chroot "$2" 2>&1); then
    printf '%s\n' "$out" | tail -30 >&2
    failed "$name failed: $2"
  fi
  echo "ok: $name ($(seconds_since "$step") s)"
  last_output=$out
}
check "longstream devices" "longstream devices"
grep -q llvmpipe <<<"$last_output" || failed "longstream devices lists no lavapipe (llvmpipe) device: $last_output"
check "longstream --version" "longstream --version"
version=$(dpkg-deb --field "$deb" Version)
[ "$last_output" = "longstream $version" ] || failed "longstream --version says '$last_output', the package $version"
check "longstream example" "cd /root && longstream example --output example --frames 4 --width 160 --height 120 &&
  test \$(ls example/*.png | wc -l) -eq 4"
check "longstream run (tiny, random weights)" "cd /root && longstream run --random-weights --config tiny --input example \
  --output out --size 112 --quiet && test \$(grep -vc '^#' out/poses/abs_pose.txt) -eq 4 && test -s out/summary.json"
check "longstream-bench --help" "longstream-bench --help | grep -q '^usage: longstream-bench'"
check "python3 -c 'import longstream'" "cd / && python3 -c 'import longstream, sys
devices = longstream.list_devices()
print(longstream.__version__, devices)
sys.exit(0 if any(\"llvmpipe\" in d.name for d in devices) else 1)'"
check "man pages" "for page in longstream longstream-run longstream-bench; do
  test -s /usr/share/man/man1/\$page.1.gz || { echo \"no man page \$page(1)\"; exit 1; }; done
  if command -v man >/dev/null; then man -w longstream; fi"
check "bash completion" "set -e
  source /usr/share/bash-completion/completions/longstream
  source /usr/share/bash-completion/completions/longstream-bench
  COMP_WORDS=(longstream ru); COMP_CWORD=1; _longstream; test \"\${COMPREPLY[*]}\" = run
  COMP_WORDS=(longstream run --mode st); COMP_CWORD=3; _longstream; test \"\${COMPREPLY[*]}\" = streaming
  COMP_WORDS=(longstream-bench --mo); COMP_CWORD=1; _longstream_bench; test \"\${COMPREPLY[*]}\" = '--model --mode'"
check "three.js for the viewer (libjs-three, recommended)" "test -s /usr/share/javascript/three/three.min.js &&
  test -s /usr/share/javascript/three/examples/js/controls/OrbitControls.js"
check "no path into the build tree" "! grep -rlF '$build_dir' /usr/bin/longstream /usr/bin/longstream-bench \
  /usr/lib/liblongstream_vk.so.* /usr/lib/python3/dist-packages/longstream*.so /usr/lib/pkgconfig/longstream-vk.pc \
  /usr/lib/cmake/longstream_vk"

echo "package test: passed in $(seconds_since "$started") s"
