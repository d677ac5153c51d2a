#!/usr/bin/env bash
# The memory-image cache through the real binary: a cached (mapped) image gives the same
# stats.json as a built one; `cache list` shows the images and the cap; a hit records the
# use, so eviction (`cache prune --max`, or a run under GRUG_CACHE_MAX_BYTES) takes the
# least recently used, never the image the run uses; damaged and old-format files are
# rebuilt; bad settings exit 2 naming the setting; the build's thread count changes no byte.
# Usage: image_cache.sh GRUGSIM WORK_DIR
set -uo pipefail
grugsim=$1 work=$2
rm -rf "$work" && mkdir -p "$work"
cache=$work/cache
fails=0
fail() { echo "FAIL: $*"; fails=$((fails+1)); }
ok() { echo "ok: $*"; }
run() { # run NAME SCENE [ENV...]: one tiny functional run into $work/NAME
  local name=$1 scene=$2; shift 2
  env "$@" "$grugsim" run --scene "$scene" --grid 32 --width 4 --height 4 --scheme both -q \
    --cache-dir "$cache" --out "$work/$name" > "$work/$name.stdout" 2> "$work/$name.stderr"
}
field() { /usr/bin/python3 -c "import json,sys; d=json.load(open(sys.argv[1])); print(eval('d'+sys.argv[2]))" "$@"; }
listing() { "$grugsim" cache list --cache-dir "$cache" > "$work/list.txt" 2>&1; }
A=proc:room:3000:1 B=proc:terrain:3000:2

run a1 $A || fail "first run of $A"
run a2 $A || fail "second run of $A"
[ "$(field "$work/a1/timing.json" "['image']['from_cache']")" = False ] || fail "first run did not build"
[ "$(field "$work/a2/timing.json" "['image']['from_cache']")" = True ] || fail "second run did not use the cache"
cmp -s "$work/a1/stats.json" "$work/a2/stats.json" && ok "stats.json from a mapped image = from a built one" \
  || fail "stats.json differs between a built and a cached image"
ka=$(field "$work/a1/stats.json" "['image']['cache_key']")
run b1 $B || fail "first run of $B"
kb=$(field "$work/b1/stats.json" "['image']['cache_key']")
listing
if grep -q "$ka" "$work/list.txt" && grep -q "$kb" "$work/list.txt" && grep -q "2 images" "$work/list.txt" &&
   grep -q "cap" "$work/list.txt"; then ok "cache list shows both images and the cap"; else fail "cache list"; cat "$work/list.txt"; fi
[ "$(grep -c 'grug 32^3' "$work/list.txt")" = 2 ] && ok "cache list shows the build parameters" || fail "no build parameters listed"
# A bounds grid is listed with its real cells per axis, a brick table with its encoding.
"$grugsim" run --scene $A --grid 32 --width 4 --height 4 --scheme grug -q --cache-dir "$cache" \
  --set build.grug.grid_fit=bounds --set build.grug.table=brick --set build.grug.table_brick=4 \
  --out "$work/fit" > /dev/null 2>&1 || fail "bounds + brick run"
cells=$(/usr/bin/python3 -c "import json,sys; print('x'.join(str(c) for c in json.load(open(sys.argv[1]))['image']['grug_build']['cells']))" "$work/fit/stats.json")
listing
grep -q "grug $cells N24 sah:8 brick4" "$work/list.txt" && ok "cache list shows a bounds grid's cells ($cells) and the table" \
  || { fail "cache list of a bounds + brick image"; cat "$work/list.txt"; }
rm -f "$cache"/img-"$(field "$work/fit/stats.json" "['image']['cache_key']")".*

# Using A makes B the least recently used: pruning to the size of one image keeps A.
run a3 $A || fail "third run of $A"
sa=$(stat -c %s "$cache/img-$ka.grugimg")
ja=$(stat -c %s "$cache/img-$ka.json")
"$grugsim" cache prune --cache-dir "$cache" --max $((sa + ja)) > "$work/prune.txt" 2>&1 || fail "cache prune"
if [ -e "$cache/img-$ka.grugimg" ] && [ ! -e "$cache/img-$kb.grugimg" ] && [ ! -e "$cache/img-$kb.json" ] &&
   grep -q "evicted $kb" "$work/prune.txt"; then ok "prune evicts the least recently used"
else fail "prune kept the wrong image"; cat "$work/prune.txt"; ls -l "$cache"; fi

# A run under a cap smaller than one image keeps its own image and evicts the rest.
run b2 $B GRUG_CACHE_MAX_BYTES=1 || fail "run of $B under a 1-byte cap"
if [ -e "$cache/img-$kb.grugimg" ] && [ ! -e "$cache/img-$ka.grugimg" ]; then ok "a run never evicts its own image"
else fail "cap eviction during a run"; ls -l "$cache"; fi
cmp -s "$work/b1/stats.json" "$work/b2/stats.json" || fail "stats.json of $B changed after a rebuild"

# Damaged and old-format entries are rebuilt, and give the same stats.
f=$cache/img-$kb.grugimg
truncate -s $(( $(stat -c %s "$f") / 2 )) "$f"
run b3 $B || fail "run with a truncated cached image (exit $?)"
[ "$(field "$work/b3/timing.json" "['image']['from_cache']")" = False ] || fail "truncated image was used"
cmp -s "$work/b1/stats.json" "$work/b3/stats.json" && ok "a truncated cached image is rebuilt" || fail "stats after a truncated image"
printf '\x02' | dd of="$f" bs=1 seek=8 conv=notrunc status=none
listing
grep -q "file format 2" "$work/list.txt" && ok "cache list names an old-format image" || { fail "old format not listed"; cat "$work/list.txt"; }
run b4 $B || fail "run with an old-format cached image"
[ "$(field "$work/b4/timing.json" "['image']['from_cache']")" = False ] || fail "old-format image was used"
run b5 $B || fail "run after the rebuild"
[ "$(field "$work/b5/timing.json" "['image']['from_cache']")" = True ] && ok "an old-format image is replaced" \
  || fail "the rebuilt image was not cached"

"$grugsim" cache prune --cache-dir "$cache" --max 0 > "$work/prune0.txt" 2>&1 || fail "prune --max 0"
listing
grep -q "0 images" "$work/list.txt" && ok "prune --max 0 empties the cache" || { fail "prune --max 0"; cat "$work/list.txt"; }

# Bad settings: exit 2, the message names the setting, nothing written.
expect2() { # expect2 PHRASE CMD...
  local phrase=$1; shift
  rm -rf "$work/bad"
  "$@" > "$work/bad.stdout" 2> "$work/bad.stderr"
  local rc=$?
  if [ $rc -ne 2 ] || ! grep -qF -- "$phrase" "$work/bad.stderr" || [ -e "$work/bad/stats.json" ]; then
    fail "($rc) $*"; cat "$work/bad.stderr"; else ok "$phrase"; fi
}
expect2 "GRUG_CACHE_MAX_BYTES=lots" env GRUG_CACHE_MAX_BYTES=lots "$grugsim" run --scene $A --grid 32 --width 2 \
  --height 2 -q --cache-dir "$cache" --out "$work/bad"
expect2 "GRUG_THREADS=0" env GRUG_THREADS=0 "$grugsim" run --scene $A --grid 32 --width 2 --height 2 -q \
  --cache-dir none --out "$work/bad"
expect2 "--max=1x" "$grugsim" cache prune --cache-dir "$cache" --max 1x
expect2 "GRUG_CACHE_MAX_BYTES=9Z" env GRUG_CACHE_MAX_BYTES=9Z "$grugsim" cache list --cache-dir "$cache"
expect2 "no cache folder" "$grugsim" cache list --cache-dir none

# The build's thread count changes no byte of the image, so no byte of stats.json.
for t in 1 3; do
  GRUG_THREADS=$t "$grugsim" run --scene proc:room:20000:4 --grid 64 --width 4 --height 4 --scheme both -q \
    --cache-dir none --out "$work/t$t" || fail "run with GRUG_THREADS=$t"
done
cmp -s "$work/t1/stats.json" "$work/t3/stats.json" && ok "GRUG_THREADS=1 and 3 give the same stats.json" \
  || fail "stats.json depends on GRUG_THREADS"

[ $fails -eq 0 ] || { echo "image_cache: $fails failures"; exit 1; }
echo "image_cache: all checks passed"
