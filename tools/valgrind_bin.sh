#!/usr/bin/env bash
# valgrind_bin.sh BUILD OUT: a tree OUT that looks like the build tree BUILD to the tests
# (DRL_BUILD=OUT), whose OUT/bin/<program> runs BUILD/bin/<program> under valgrind's memcheck:
# any memory error or definite leak makes the program exit 99 (so the test that ran it fails),
# with valgrind's report on stderr. Non-ELF programs (drl-hil, Python) are linked as they are.
# BUILD must not use -march=native (configure it with -DDRL_NATIVE=OFF): valgrind cannot run
# AVX-512 code. Used by `make valgrind`.
set -euo pipefail
usage() { echo "usage: valgrind_bin.sh BUILD OUT"; sed -n '2,7p' "$0" | sed 's/^# \{0,1\}//'; }
for a in "$@"; do
    case "$a" in
        -h|--help) usage; exit 0 ;;
        -*) echo "valgrind_bin.sh: unknown option $a" >&2; usage >&2; exit 2 ;;
    esac
done
[ $# -eq 2 ] || { usage >&2; exit 2; }
BUILD=$(cd "$1" && pwd) OUT=$2
[ -d "$BUILD/bin" ] || { echo "valgrind_bin.sh: $BUILD/bin: no such folder (build first)" >&2; exit 2; }
command -v valgrind >/dev/null || { echo "valgrind_bin.sh: valgrind not installed (make deps)" >&2; exit 2; }
rm -rf "$OUT/bin"
mkdir -p "$OUT/bin" "$OUT/work"
ln -sfn "$BUILD/lcmtypes" "$OUT/lcmtypes"
for p in "$BUILD"/bin/*; do
    name=$(basename "$p")
    [ "$name" = fuzz_proto_parser ] && continue  # clang ASan build: not for valgrind
    if [ "$(head -c 4 "$p" | od -An -c | tr -d ' ')" = '177ELF' ]; then
        cat > "$OUT/bin/$name" <<WRAP
#!/bin/sh
exec valgrind --quiet --error-exitcode=99 --leak-check=full --errors-for-leak-kinds=definite \\
    --show-leak-kinds=definite --track-origins=yes "$p" "\$@"
WRAP
        chmod +x "$OUT/bin/$name"
    else
        ln -s "$p" "$OUT/bin/$name"
    fi
done
echo "valgrind_bin.sh: $(ls "$OUT/bin" | wc -l) programs in $OUT/bin"
