#!/usr/bin/env bash
# ctest "install": `cmake --install` into a scratch prefix, the prefix moved, then used as a consumer would: the
# moved focustool (its libraries and colour config found beside it), a CMake project with
# find_package(focus CONFIG REQUIRED), a program built from pkg-config's flags, and the Python package.
# Usage: install_test.sh BUILD_DIR SCRATCH_DIR CXX_COMPILER [COMPILER_LAUNCHER]; FOCUS_PYTHON: the interpreter
# the Python package is built for.
set -euo pipefail
build=$1 scratch=$2 cxx=$3 launcher=${4:-}
here=$(cd "$(dirname "$0")" && pwd)
fail() { echo "install test: $*" >&2; exit 1; }

rm -rf "$scratch"
mkdir -p "$scratch"
cmake --install "$build" --prefix "$scratch/staged" > "$scratch/install.log"
mv "$scratch/staged" "$scratch/moved"
prefix=$scratch/moved
libdir=$(dirname "$(find "$prefix" -name libfocus.so)")
unset OCIO  # the shipped config must be found beside the library

loaded=$(ldd "$prefix/bin/focustool" | awk '$1 == "libfocus_cli.so" { print $3 }')
[ "$(realpath "$loaded")" = "$(realpath "$libdir/libfocus_cli.so")" ] \
  || fail "the moved focustool loads '$loaded', not $libdir/libfocus_cli.so"
"$prefix/bin/focustool" --lensinfo:focal=55:fstop=2.8:focus=550:units=mm > "$scratch/lensinfo.json"
# Writing a PNG encodes through the shipped OCIO config.
"$prefix/bin/focustool" --samplescene:width=64:height=48 --lens:focal=35:fstop=1.4:focus=1.1 --defocus \
  -o "$scratch/dof.png"
[ -s "$scratch/dof.png" ] || fail "the moved focustool wrote no dof.png"

cmake -S "$here/consumer" -B "$scratch/consumer" -DCMAKE_BUILD_TYPE=Release -DCMAKE_PREFIX_PATH="$prefix" \
  -DCMAKE_CXX_COMPILER="$cxx" ${launcher:+-DCMAKE_CXX_COMPILER_LAUNCHER="$launcher"} > "$scratch/consumer.log"
cmake --build "$scratch/consumer" >> "$scratch/consumer.log" || fail "the consumer project does not build: $scratch/consumer.log"
"$scratch/consumer/consumer" > "$scratch/consumer.txt"

export PKG_CONFIG_PATH=$libdir/pkgconfig
flags=$(pkg-config --cflags --libs focus-cli) || fail "pkg-config does not find focus-cli in $PKG_CONFIG_PATH"
case " $flags " in *" -lfocus "*) ;; *) fail "pkg-config --libs focus-cli lacks -lfocus: $flags" ;; esac
# shellcheck disable=SC2086  # the flags are words
$launcher "$cxx" -std=c++17 "$here/consumer/main.cpp" $flags -Wl,-rpath,"$libdir" -o "$scratch/pc_consumer"
"$scratch/pc_consumer" > "$scratch/pc_consumer.txt"
cmp "$scratch/consumer.txt" "$scratch/pc_consumer.txt" || fail "the CMake and pkg-config builds print differently"

/usr/bin/env python3 - "$scratch" "$prefix" <<'PY'
import json, os, sys
scratch, prefix = sys.argv[1:]
printed = dict(line.split(" ", 1) for line in open(os.path.join(scratch, "consumer.txt")).read().splitlines())
info = json.load(open(os.path.join(scratch, "lensinfo.json")))
for key in ("hyperfocal_mm", "near_mm", "far_mm"):
    assert float(printed[key]) == info[key], f"{key}: consumer {printed[key]}, focustool --lensinfo {info[key]}"
config = os.path.realpath(printed["config"])
expected = os.path.realpath(os.path.join(prefix, "share/focus/configs/focus.ocio"))
assert config == expected, f"the library found its config at {config!r}, not {expected!r}"
PY
# The Python package, where the build made one, run by the interpreter it is built for ($FOCUS_PYTHON): it loads
# the moved libraries.
package=$(find "$prefix" -path '*/focus/__init__.py')
if [ -n "$package" ] && [ -n "${FOCUS_PYTHON:-}" ]; then
  PYTHONPATH=$(dirname "$(dirname "$package")") "$FOCUS_PYTHON" - "$libdir" "$scratch/lensinfo.json" <<'PY'
import json, os, sys
import focus
libdir, lensinfo = sys.argv[1:]
loaded = {line.split()[-1] for line in open("/proc/self/maps") if "libfocus" in line}
expected = {os.path.realpath(os.path.join(libdir, name)) for name in ("libfocus.so", "libfocus_cli.so")}
assert {os.path.realpath(path) for path in loaded} == expected, f"the module loaded {loaded}, not {expected}"
lens = focus.Lens(focal=55, fstop=2.8, focus=550, units="mm")
assert focus.lensinfo(lens) == json.load(open(lensinfo)), "the installed module's lensinfo differs from focustool's"
PY
  "$prefix/bin/focustool-farm" --help > /dev/null || fail "the moved focustool-farm does not run"
fi
echo "install test: the moved tree at $prefix works"
