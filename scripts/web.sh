#!/usr/bin/env bash
# The web side of gaitlab. `scripts/web.sh setup` installs web/package.json's pinned
# packages from the npm registry into web/node_modules (three.js, esbuild,
# playwright-core; `npm ci`, so web/package-lock.json decides) and bundles the replay
# viewer (web/src/viewer.js with three.js) into .deps/web/viewer.js, which every
# replay page embeds (crates/gait-runs/build.rs). Running it again is a no-op unless
# the lock file or the viewer changed.
#
# `scripts/web.sh test [GAITLAB]` installs Debian's chromium when it is missing, writes
# two replays and a smoke reproduction (its report.html and every replay) with the
# gaitlab program (default: the debug build) into target/page-test/, and loads each
# page in headless Chromium (web/test/pages.mjs).
set -euo pipefail

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
web="${root}/web"
out="${root}/.deps/web/viewer.js"
action="${1:-setup}"

need() {
    command -v "$1" >/dev/null || {
        echo "web: $1 is needed (apt-get install nodejs npm)" >&2
        exit 1
    }
}

setup() {
    need node
    need npm
    local stamp="${web}/node_modules/.lock.sha256"
    local want
    want="$(sha256sum "${web}/package-lock.json" | cut -d' ' -f1)"
    if [ "$(cat "${stamp}" 2>/dev/null || true)" != "${want}" ]; then
        echo "web: installing web/package-lock.json's packages from the npm registry" >&2
        # No install scripts: esbuild's binary comes as its own package.
        (cd "${web}" && npm ci --ignore-scripts --no-audit --no-fund --loglevel=error)
        echo "${want}" > "${stamp}"
    fi
    if [ ! -f "${out}" ] || [ "${web}/src/viewer.js" -nt "${out}" ] ||
        [ "${stamp}" -nt "${out}" ]; then
        mkdir -p "$(dirname "${out}")"
        # Bundle beside, then rename: a build never sees half a viewer.
        (cd "${web}" && ./node_modules/.bin/esbuild src/viewer.js --bundle --minify \
            --format=iife --target=es2020 --log-level=warning --outfile="${out}.part.js")
        mv -f "${out}.part.js" "${out}"
        echo "web: replay viewer bundled into ${out}" >&2
    fi
}

browser() {
    if ! command -v chromium >/dev/null; then
        echo "web: installing Debian's chromium for the page tests" >&2
        local sudo=()
        [ "$(id -u)" -eq 0 ] || sudo=(sudo)
        "${sudo[@]}" apt-get update -qq
        DEBIAN_FRONTEND=noninteractive "${sudo[@]}" apt-get install -y -qq chromium >/dev/null
    fi
}

case "${action}" in
    setup) setup ;;
    test)
        setup
        browser
        gaitlab="${2:-}"
        if [ -z "${gaitlab}" ]; then
            # The debug build, brought up to date with the viewer just bundled.
            (cd "${root}" && cargo build --quiet -p gaitlab)
            gaitlab="${root}/target/debug/gaitlab"
        fi
        pages="${root}/target/page-test"
        rm -rf "${pages}"
        mkdir -p "${pages}"
        "${gaitlab}" view baseline:normal --seconds 5 --out "${pages}/baseline-normal.html" >/dev/null
        "${gaitlab}" view baseline:normal --seconds 2 --terrain bumps-1cm \
            --out "${pages}/baseline-bumps.html" >/dev/null
        # Every other robot's walk: a sole of several boxes, another body.
        for robot in "${root}"/robots/*/; do
            name="$(basename "${robot}")"
            [ "${name}" = nao ] && continue
            "${gaitlab}" --robot "${name}" view baseline:normal --seconds 2 \
                --out "${pages}/baseline-${name}.html" >/dev/null
        done
        # A level-3 task on two smoke activities: its replay draws the marker.
        task="${pages}/task"
        mkdir -p "${task}"
        printf 'extends = "%s"\n[activity.turn_left]\nmax_episode_s = 1.0\n[activity.walk_backward]\ngoal_distance_m = 0.3\nmax_episode_s = 1.0\n[goto]\nactivities = ["turn_left", "walk_backward"]\ntotal_steps = 6\neval_every_steps = 6\ncheck_markers = 1\nmax_episode_s = 3.0\n' \
            "${root}/crates/gaitlab/tests/data/smoke_gait.toml" > "${task}/preset.toml"
        "${gaitlab}" poses learn --preset "${task}/preset.toml" --pose 1 --out "${task}/poses" >/dev/null 2>&1
        for a in turn_left walk_backward; do
            "${gaitlab}" activity learn "${a}" --poses "${task}/poses/poses.toml" --preset "${task}/preset.toml" \
                --steps 20 --robust-trials 1 --fall-module "${task}/poses/fall" --out "${task}/activities/${a}" >/dev/null
        done
        "${gaitlab}" task learn goto --activities "${task}/activities" --preset "${task}/preset.toml" \
            --trials 1 --fall-module "${task}/poses/fall" --out "${task}/goto" >/dev/null
        "${gaitlab}" view "task:${task}/goto" --preset "${task}/preset.toml" --out "${pages}/task-goto.html" >/dev/null
        # A whole reproduction on the smoke tests' tiny preset: its report and every
        # replay it wrote.
        "${gaitlab}" reproduce --preset "${root}/crates/gaitlab/tests/data/smoke.toml" \
            --robust-trials 2 --baseline-trials 1 --out "${pages}/run" \
            >/dev/null 2>"${pages}/reproduce.log" || { cat "${pages}/reproduce.log" >&2; exit 1; }
        node "${web}/test/pages.mjs" "${pages}"/*.html "${pages}/run/report.html" \
            "${pages}"/run/walk/*/replay.html "${pages}"/run/baseline/replay-*.html
        ;;
    *) echo "usage: scripts/web.sh [setup|test [GAITLAB]]" >&2; exit 2 ;;
esac
