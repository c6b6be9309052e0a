# Sourced by scripts/test.sh and scripts/sanitize.sh. new_build_opts <build folder> prints, one a
# line, the options for a build folder that does not exist yet (a clean clone, CI: one build from
# scratch): Ninja (scripts/install-deps.sh installs it), which starts a target's files as soon as
# their headers exist rather than after every library the target links, so both cores stay busy;
# and NADIR_UNITY_BUILD=ON (CMakeLists.txt: unity batches). An existing build folder (a
# developer's, with ccache) keeps its generator and its NADIR_UNITY_BUILD; NADIR_UNITY_BUILD=ON or
# OFF in the environment sets it either way.
new_build_opts() {
  if [ ! -f "$1/CMakeCache.txt" ] && command -v ninja >/dev/null; then echo "-GNinja"; fi
  if [ -n "${NADIR_UNITY_BUILD:-}" ]; then
    echo "-DNADIR_UNITY_BUILD=$NADIR_UNITY_BUILD"
  elif [ ! -f "$1/CMakeCache.txt" ]; then
    echo "-DNADIR_UNITY_BUILD=ON"
  fi
}
