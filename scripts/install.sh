#!/bin/sh
# install.sh: the file copying of `make install` / `make uninstall` (mk/install.mk). Every file
# installed is listed, relative to the prefix, in share/arrest/MANIFEST, so that uninstall removes
# exactly those files (and the directories of ours that became empty), nothing else.
#
#   install.sh begin ROOT                       start a new manifest (ROOT = DESTDIR + PREFIX)
#   install.sh put ROOT MODE DIR FILE...        install each FILE as ROOT/DIR/NAME
#   install.sh tree ROOT SRC DIR                install the files under SRC as ROOT/DIR/...
#   install.sh end ROOT                         list the manifest itself, move it into place
#   install.sh uninstall ROOT                   remove what the manifest lists
set -eu
cmd=${1:?usage: install.sh begin|put|tree|end|uninstall ROOT ...}
root=${2:?install.sh: ROOT missing}
manifest=share/arrest/MANIFEST
tmp="$root/$manifest.tmp"

case $cmd in
begin)
    install -d "$root/share/arrest"
    : >"$tmp"
    ;;
put)
    mode=$3
    dir=$4
    shift 4
    install -d "$root/$dir"
    for f in "$@"; do
        install -m "$mode" "$f" "$root/$dir/$(basename "$f")"
        echo "$dir/$(basename "$f")" >>"$tmp"
    done
    ;;
tree)
    src=$3
    dir=$4
    (cd "$src" && find . -type f | sed 's|^\./||' | LC_ALL=C sort) | while read -r f; do
        install -d "$root/$dir/$(dirname "$f")"
        install -m 644 "$src/$f" "$root/$dir/$f"
        echo "$dir/$f" >>"$tmp"
    done
    ;;
end)
    echo "$manifest" >>"$tmp"
    mv "$tmp" "$root/$manifest"
    echo "install: $(wc -l <"$root/$manifest") files under $root (list: $root/$manifest)"
    ;;
uninstall)
    if [ ! -f "$root/$manifest" ]; then
        echo "uninstall: $root/$manifest not found: nothing installed there" >&2
        exit 1
    fi
    n=0
    # the manifest is its own last entry: read it whole first
    list=$(cat "$root/$manifest")
    for f in $list; do
        rm -f "$root/$f"
        n=$((n + 1))
    done
    # directories of ours only, deepest first, when empty
    for f in $list; do
        case $f in
        include/arrest/* | share/arrest/*) dirname "$f" ;;
        esac
    done | LC_ALL=C sort -ru | while read -r d; do
        while [ "$d" != include ] && [ "$d" != share ] && [ "$d" != . ]; do
            rmdir "$root/$d" 2>/dev/null || break
            d=$(dirname "$d")
        done
    done
    echo "uninstall: removed $n files from $root"
    ;;
*)
    echo "install.sh: unknown command '$cmd'" >&2
    exit 2
    ;;
esac
