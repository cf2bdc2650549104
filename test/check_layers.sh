#!/bin/sh
# The layers point down (docs/architecture.md): core < CANE < CAST < firmware; host uses core only;
# sim/ uses the library only; cli/ uses the library, sim/ and itself. Each public header states its
# layer ("Layer: <name>" in its first comment); a source under src/<layer>/ or a header of a layer
# may include only headers of its own or a lower layer, and src/ never includes sim/ or cli/.
# Exit 1 with file:line for every include that points up, and for every module (src/, sim/,
# cli/) or folder (src/*, cli/*, ports/*) the diagram of docs/architecture.md leaves out.
set -eu
cd "$(dirname "$0")/.."

rank() {
    case "$1" in
        core) echo 0 ;; cane) echo 1 ;; cast) echo 2 ;; firmware) echo 3 ;; host) echo 10 ;;
        api) echo 99 ;; *) echo -1 ;;
    esac
}
layer_of_header() {
    sed -n 's/^ \* Layer: \([a-zA-Z]*\).*/\1/p' "include/arrest/$1" | head -1 | tr 'A-Z' 'a-z'
}
allowed() { # allowed FROM_LAYER TO_LAYER
    if [ "$1" = host ]; then [ "$2" = core ] || [ "$2" = host ]; return; fi
    [ "$2" != host ] && [ "$2" != api ] && [ "$(rank "$2")" -le "$(rank "$1")" ]
}
bad=0
n_checked=0
for h in include/arrest/*.h; do
    l=$(layer_of_header "$(basename "$h")")
    if [ "$(rank "$l")" -lt 0 ]; then
        echo "$h:1: no 'Layer: <core|cane|cast|firmware|host|api>' line in the header comment"
        bad=1
    fi
done
check_file() { # check_file FILE LAYER
    grep -n '#include "' "$1" | while IFS= read -r line; do
        ln=${line%%:*}
        inc=$(printf '%s\n' "$line" | sed 's/.*#include "\([^"]*\)".*/\1/')
        case "$inc" in
            arrest/*)
                to=$(layer_of_header "${inc#arrest/}")
                if ! allowed "$2" "$to"; then
                    echo "$1:$ln: layer $2 includes $inc (layer $to)"; echo x >> "$tmp"
                fi ;;
            ../core/*) ;;
            ../*|*/*)
                echo "$1:$ln: layer $2 includes $inc (outside include/arrest and src/core)"
                echo x >> "$tmp" ;;
        esac
    done
}
tmp=$(mktemp)
trap 'rm -f "$tmp"' EXIT
for h in include/arrest/*.h; do
    check_file "$h" "$(layer_of_header "$(basename "$h")")"
    n_checked=$((n_checked + 1))
done
for d in core cane cast firmware host; do
    for f in src/$d/*.c src/$d/*.h; do
        [ -f "$f" ] || continue
        check_file "$f" "$d"
        n_checked=$((n_checked + 1))
    done
done
# sim/ is host code over the library: no tool code (cli/) in it
cli_headers=$(for h in cli/*/*.h; do basename "$h"; done | sort -u)
for f in sim/*.c sim/*.h; do
    [ -f "$f" ] || continue
    n_checked=$((n_checked + 1))
    for ch in $cli_headers; do
        if [ -f "sim/$ch" ]; then continue; fi
        grep -n "#include \"$ch\"" "$f" | while IFS= read -r line; do
            echo "$f:${line%%:*}: sim/ includes the tools' header $ch"; echo x >> "$tmp"
        done
    done
done
# docs/architecture.md draws every module and folder the tree has (its first ``` block)
diagram=$(awk '/^```/ { n++; next } n == 1' docs/architecture.md)
drawn() { printf '%s\n' "$diagram" | grep -q -w -- "$1"; }
for f in src/*/*.c src/*/*.h sim/*.c sim/*.h cli/*/*.c; do
    [ -f "$f" ] || continue
    m=$(basename "$f"); m=${m%.[ch]}; m=${m#arrest-}
    case "$m" in *_priv|*_simd) continue ;; esac # a module's private header
    if ! drawn "$m"; then
        echo "docs/architecture.md:1: the diagram does not draw $f ($m)"; echo x >> "$tmp"
    fi
done
for d in src/*/ sim/ cli/*/ ports/*/; do
    d=${d%/}; b=$(basename "$d")
    if ! drawn "$b"; then
        echo "docs/architecture.md:1: the diagram does not draw the folder $d"; echo x >> "$tmp"
    fi
done
if [ -s "$tmp" ] || [ $bad -ne 0 ]; then
    echo "check-layers: FAILED"; exit 1
fi
echo "check-layers: $n_checked files, every include points to its own or a lower layer;" \
    "docs/architecture.md draws every module and folder"
