#!/usr/bin/env bash
# README's first command, timed as a newcomer meets it: in a fresh minimal Debian 12 chroot
# (debootstrap --variant=minbase bookworm), on a copy of the committed tree (git archive
# HEAD), as root. Prints the packages apt installed, the MB it fetched and installed, the
# wall and CPU time of each `&&` part (the CPU time tells the cost on a busy machine too),
# the time in all, and the example's first-frame time. Needs root, debootstrap and the
# network to deb.debian.org; everything lives under WORK (default: a temp folder; the chroot
# is removed at the end unless KEEP=1, its tarball kept for the next time, or taken from
# LONGSTREAM_CHROOT_TARBALL).
# CCACHE_DIR=... checks the command quickly instead (compilers through that ccache, installed
# in the chroot first): it still proves the command works on a fresh machine, not its time.
#   benchmarks/fresh_machine/readme_first_command.sh [WORK]
set -euo pipefail
src="$(cd "$(dirname "$0")/../.." && pwd)"
work="${1:-$(mktemp -d)}"
mkdir -p "$work"
root="$work/root"
tarball="${LONGSTREAM_CHROOT_TARBALL:-$work/bookworm-minbase.tgz}"
mounted=()
cleanup() {
  for ((i = ${#mounted[@]} - 1; i >= 0; i--)); do umount -l "${mounted[i]}" 2>/dev/null || true; done
  [ "${KEEP:-0}" = 1 ] || rm -rf "$root"
}
trap cleanup EXIT
[ "$(id -u)" = 0 ] || { echo "readme_first_command.sh: needs root (chroot, mount)" >&2; exit 1; }

rm -rf "$root"
if [ ! -f "$tarball" ]; then
  echo "debootstrap: a minimal Debian 12 into $root ..." >&2
  debootstrap --variant=minbase bookworm "$root" http://deb.debian.org/debian >"$work/debootstrap.log"
  tar -C "$root" -czf "$tarball" .
else
  mkdir -p "$root" && tar -C "$root" -xzf "$tarball"
fi
cp /etc/resolv.conf "$root/etc/resolv.conf"
for fs in proc sys dev; do mount --bind "/$fs" "$root/$fs"; mounted+=("$root/$fs"); done
mkdir -p "$root/src" && git -C "$src" archive HEAD | tar -C "$root/src" -x

# The command exactly as README.md's first code block has it, each `&&` part timed.
cmd=$(awk '/^    apt-get update/ {sub(/^    /, ""); print; exit}' "$src/README.md")
{
  echo 'set -eo pipefail; cd /src'
  awk -v RS=' && ' 'NF {
    sub(/\n$/, ""); split($0, w, " ");
    printf "TIMEFORMAT=\"part %s %s: %%0R s (CPU: %%0U s user, %%0S s system)\"; time { %s; }\n", w[1], w[2], $0 }' <<<"$cmd"
} >"$root/src/first_command.sh"
launcher=()
if [ -n "${CCACHE_DIR:-}" ]; then
  chroot "$root" bash -c "apt-get update -qq && apt-get install -y -qq --no-install-recommends ccache" >/dev/null
  mkdir -p "$root/ccache" && mount --bind "$CCACHE_DIR" "$root/ccache" && mounted+=("$root/ccache")
  launcher=(CCACHE_DIR=/ccache CCACHE_BASEDIR=/ CCACHE_COMPILERCHECK=content CMAKE_CXX_COMPILER_LAUNCHER=ccache)
  echo "(through ccache: a check that the command works, not its time)"
fi
chroot "$root" dpkg-query -W -f '${Package}\n' | sort >"$work/before.txt"
start=$(date +%s)
chroot "$root" /usr/bin/env -i PATH=/usr/sbin:/usr/bin:/sbin:/bin HOME=/root DEBIAN_FRONTEND=noninteractive "${launcher[@]}" \
  bash /src/first_command.sh >"$work/first_command.log" 2>&1 || { tail -20 "$work/first_command.log"; exit 1; }
end=$(date +%s)
chroot "$root" dpkg-query -W -f '${Package}\n' | sort >"$work/after.txt"

packages=$(comm -13 "$work/before.txt" "$work/after.txt" | wc -l)
fetched=$(grep -o 'Need to get [0-9.,]* [kMG]B' "$work/first_command.log" | head -1 | sed 's/Need to get //')
installed=$(grep -o 'After this operation, [0-9.,]* [kMG]B' "$work/first_command.log" | head -1 |
            sed 's/After this operation, //')
first=$(grep -o '"first_result_s": *[0-9.]*' "$root/src/example/out/summary.json" | sed 's/.*: *//')
echo "README's first command in a fresh Debian 12 minbase chroot ($(nproc) cores, load $(cut -d' ' -f1-3 /proc/loadavg) at the end):"
echo "  $packages packages installed, $fetched fetched, $installed installed; $(( (end - start + 30) / 60 )) min in all ($((end - start)) s)"
grep '^part ' "$work/first_command.log" | sed 's/^part /  /'
echo "  first frame: ${first:-?} s after the run started (summary.json timings.first_result_s)"
