#!/usr/bin/env bash
# The installed package works for a user's project: `cmake --install` into a fresh prefix, then configure, build
# and run tests/install/consumer (find_package(artvs), artvs::artvs), and check that docs/library.md's C++ snippet is
# that program. Usage: test_install.sh BUILD_DIR SOURCE_DIR
set -euo pipefail
build=$1 src=$2
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cmake --install "$build" --prefix "$work/prefix" >"$work/install.log" 2>&1 ||
  { cat "$work/install.log"; echo "FAIL: cmake --install"; exit 1; }
test -f "$work/prefix/include/artvs/artvs.h" || { echo "FAIL: umbrella header not installed"; exit 1; }
test -f "$work/prefix/include/artvs/version.h" || { echo "FAIL: version.h not installed"; exit 1; }
config=$(find "$work/prefix" -name artvsConfig.cmake | head -1)
test -n "$config" || { echo "FAIL: artvsConfig.cmake not installed"; exit 1; }
test -x "$work/prefix/bin/artvs" || { echo "FAIL: the CLI is not installed"; exit 1; }
# A version the package is not: refused by find_package.
mkdir -p "$work/old"
printf 'cmake_minimum_required(VERSION 3.25)\nproject(x LANGUAGES CXX)\nfind_package(artvs 9.0 REQUIRED)\n' \
  >"$work/old/CMakeLists.txt"
if cmake -S "$work/old" -B "$work/old/b" -DCMAKE_PREFIX_PATH="$work/prefix" >"$work/old.log" 2>&1; then
  echo "FAIL: find_package(artvs 9.0) accepted version $(grep -o 'PACKAGE_VERSION "[^"]*"' -r "$work/prefix" | head -1)"
  exit 1
fi
generator=()
command -v ninja >/dev/null && generator=(-G Ninja)
cmake -S "$src/tests/install/consumer" -B "$work/consumer" "${generator[@]}" -DCMAKE_BUILD_TYPE=Release \
  -DCMAKE_PREFIX_PATH="$work/prefix" >"$work/configure.log" || { cat "$work/configure.log"; exit 1; }
cmake --build "$work/consumer" >"$work/build.log" 2>&1 || { cat "$work/build.log"; exit 1; }
rc=0
out=$(OMP_WAIT_POLICY=PASSIVE "$work/consumer/servo_step" 2>&1) || rc=$?
echo "$out"
[ "$rc" -eq 0 ] || { echo "FAIL: the consumer program exited with status $rc"; exit 1; }
grep -q "^artvs [0-9.]*, coarse phase: [0-9]* matches, rank 6, twist" <<<"$out" || { echo "FAIL: unexpected output"; exit 1; }
# The Python module, where it was built, imports from the installed tree with Debian's interpreter.
module=$(find "$work/prefix" -name 'artvs*.so' -path '*dist-packages*' | head -1)
if [ -n "$module" ]; then
  PYTHONPATH=$(dirname "$module") OMP_WAIT_POLICY=PASSIVE /usr/bin/python3 -c \
    'import artvs, sys; b = artvs.open_backbone("builtin"); print("python:", artvs.__file__, b.name)' ||
    { echo "FAIL: the installed Python module does not import"; exit 1; }
elif [ -d "$build/python" ] && find "$build/python" -name 'artvs*.so' | grep -q .; then
  echo "FAIL: the Python module was built but not installed"; exit 1
fi
# docs/library.md shows this program (between its cpp fence after the marker line).
awk '/<!-- snippet: tests\/install\/consumer\/main.cpp -->/{f=1; next} f && /^```cpp/{g=1; next} g && /^```/{exit} g' \
  "$src/docs/library.md" >"$work/readme_snippet.cpp"
if ! diff -u "$src/tests/install/consumer/main.cpp" "$work/readme_snippet.cpp"; then
  echo "FAIL: docs/library.md's C++ snippet differs from tests/install/consumer/main.cpp"
  exit 1
fi
echo "install test passed"
