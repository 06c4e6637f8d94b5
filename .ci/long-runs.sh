#!/usr/bin/env bash
# The long-run memory figures of the README's Reliability section (not run by CI: hours).
#   bash .ci/long-runs.sh window [MINUTES]   # the window under Xvfb at 50x, field on; RSS each minute
#   bash .ci/long-runs.sh render [FRAMES]    # `render` of FRAMES frames at 640x360; RSS every 10 s
# Needs a release build (cargo build --release), Xvfb and ImageMagick's `import` (window).
# Writes rss.csv (and screenshots) into $OUT (default: ./long-run-<mode>).
set -euo pipefail
cd "$(dirname "$0")/.."
mode="${1:-window}"
bin="$PWD/target/release/flockfield"
out="${OUT:-$PWD/long-run-$mode}"
mkdir -p "$out"
export WGPU_BACKEND="${WGPU_BACKEND:-vulkan}"
export XDG_RUNTIME_DIR="${XDG_RUNTIME_DIR:-$(mktemp -d)}"
rss() { awk '/VmRSS/{print $2}' "/proc/$1/status" 2>/dev/null || true; }
case "$mode" in
window)
    minutes="${2:-120}"
    Xvfb :78 -screen 0 1280x800x24 >"$out/xvfb.log" 2>&1 &
    xvfb=$!
    sleep 2
    DISPLAY=:78 "$bin" run --speed 50 >"$out/app.log" 2>&1 &
    app=$!
    echo "minute,rss_kb" >"$out/rss.csv"
    for minute in $(seq 0 "$minutes"); do
        kill -0 "$app" 2>/dev/null || { echo "the window exited at minute $minute" >&2; exit 1; }
        echo "$minute,$(rss "$app")" >>"$out/rss.csv"
        if [ $((minute % 60)) -eq 1 ]; then DISPLAY=:78 import -window root "$out/shot_$minute.png" || true; fi
        [ "$minute" -lt "$minutes" ] && sleep 60
    done
    kill "$app" "$xvfb"
    ;;
render)
    frames="${2:-10000}"
    t_end=$(awk -v f="$frames" 'BEGIN { printf "%.1f", (f - 1) / 10 }')
    env -u DISPLAY "$bin" render arrowhead --t-end "$t_end" --fps 10 --size 640x360 \
        --field leader --out "$out/frames" >"$out/render.log" 2>&1 &
    render=$!
    echo "secs,rss_kb" >"$out/rss.csv"
    secs=0
    while kill -0 "$render" 2>/dev/null; do
        echo "$secs,$(rss "$render")" >>"$out/rss.csv"
        sleep 10
        secs=$((secs + 10))
    done
    wait "$render"
    rm -rf "$out/frames"
    ;;
*)
    echo "usage: bash .ci/long-runs.sh window [MINUTES] | render [FRAMES]" >&2
    exit 2
    ;;
esac
echo "first and last samples:"; sed -n '2p;$p' "$out/rss.csv"
