#!/usr/bin/env bash
# Mutation testing with cargo-mutants: every mutant of a package's code is built and run
# against that package's own tests, so the score says how much of the package its own
# tests pin down. Usage:
#
#   docs/mutants.sh [PACKAGE ...]      (default: whitted-geometry whitted-shading)
#   docs/mutants.sh integrator         the integrator's core: the functions of
#                                      crates/render/src/integrator.rs that shade and follow
#                                      a path, against the whitted package's tests
#
# MUTANTS_ITERATE=1 retests only the mutants the previous run left uncaught.
# It installs cargo-mutants if missing, works in a scratch clone of HEAD (the working
# tree is never touched), and leaves each package's report in
# target/mutants/PACKAGE/mutants.out (caught.txt, missed.txt, unviable.txt, timeout.txt).
# The last line per package is the score that docs/testing.md quotes. It is slow: about
# 2.5 s a mutant for whitted-shading (220 in 9 min), 2.7 s for whitted-geometry (537 in
# 24 min) on a 2-core machine. Not part of .ci/run.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
packages=("$@")
[ ${#packages[@]} -gt 0 ] || packages=(whitted-geometry whitted-shading)
command -v cargo-mutants >/dev/null 2>&1 || cargo install cargo-mutants --locked
scratch="$(mktemp -d)"
trap 'rm -rf "$scratch"' EXIT
git -C "$root" worktree add --detach -q "$scratch/tree" HEAD
trap 'git -C "$root" worktree remove --force "$scratch/tree"; rm -rf "$scratch"' EXIT
for p in "${packages[@]}"; do
  out="$root/target/mutants/$p"
  mkdir -p "$out"
  args=(-p "$p" --test-package "$p")
  if [ "$p" = integrator ]; then
    args=(-p whitted --test-package whitted --file crates/render/src/integrator.rs
      --re 'Tracer.*::(trace|mirror_chain|shaded|local_terms|next_bounce)\b|ShadowRays')
  fi
  # MUTANTS_ITERATE=1: test again only what the last run in $out did not catch.
  [ "${MUTANTS_ITERATE:-0}" = 1 ] && args+=(--iterate)
  (cd "$scratch/tree" && cargo mutants "${args[@]}" --in-place --timeout 120 \
      --no-shuffle --output "$out") | tail -1 || true
done
