# The system packages some tests need, checked (sourced by test-all.sh, memcheck.sh,
# python-tests.sh). The scripts install none: .ci/run does, as root. For a user each check
# that fails prints, on a line starting SKIP:, what is skipped and the one command that
# installs the missing package, and the caller skips only the test that needs it. With
# LAMFIN_REQUIRE_ALL=1 (.ci/run sets it) a missing package is an error instead: CI runs all.

# skip WHAT PACKAGE...: says WHAT is skipped and how to install the packages (Debian names).
skip() {
    local what=$1
    shift
    local sudo=""
    [ "$(id -u)" = 0 ] || sudo="sudo "
    local cmd="${sudo}apt-get install $*"
    if ! command -v apt-get >/dev/null 2>&1; then
        cmd="your system's package manager: the Debian packages are $*"
    fi
    if [ "${LAMFIN_REQUIRE_ALL:-0}" = 1 ]; then
        echo "FAIL: $what: missing $* (LAMFIN_REQUIRE_ALL=1: nothing may be skipped)" >&2
        exit 1
    fi
    echo "SKIP: $what: needs $*; install with: $cmd"
    noted_skip "$what"
}

# noted_skip WHAT: adds WHAT to the file $LAMFIN_SKIPPED names (test-all.sh's summary reads it).
noted_skip() {
    [ -z "${LAMFIN_SKIPPED:-}" ] || echo "$1" >>"$LAMFIN_SKIPPED"
}

# libclang, for bindgen in fmi-sys (examples/fmi-importer). A LIBCLANG_PATH decides alone, as
# it does for clang-sys; Debian's libclang-dev brings clang's headers too, which bindgen needs.
have_libclang() {
    if [ -n "${LIBCLANG_PATH:-}" ]; then
        compgen -G "$LIBCLANG_PATH/libclang*" >/dev/null || [ -f "$LIBCLANG_PATH" ]
        return
    fi
    if command -v dpkg-query >/dev/null 2>&1; then
        dpkg-query -W -f='${Status}\n' 'libclang-*dev' 2>/dev/null | grep -q 'ok installed'
        return
    fi
    { ldconfig -p 2>/dev/null | grep -q 'libclang[-.0-9]*\.so'; } \
        || compgen -G '/usr/lib*/llvm*/lib/libclang*' >/dev/null \
        || compgen -G '/Library/Developer/CommandLineTools/usr/lib/libclang*' >/dev/null
}

# A Python venv: ./venv as made, or a python3 that can make one (Debian: python3-venv).
have_python_venv() {
    [ -x venv/bin/python ] || "${PYTHON:-python3}" -c 'import ensurepip, venv' >/dev/null 2>&1
}

# wine's 64-bit loader, for the Windows binary's tests (tests/fmu_win64.rs): wine64 or wine on
# PATH, or Debian's /usr/lib/wine/wine64 (Debian's wine64 package puts no command on PATH).
have_wine() {
    [ -n "${LAMFIN_WINE:-}" ] || command -v wine64 >/dev/null 2>&1 \
        || command -v wine >/dev/null 2>&1 || [ -x /usr/lib/wine/wine64 ]
}

# skip_platform PLATFORM WHY: the tests of an FMU binary fmu-build left out (a cross tool was
# missing); WHY ends with the command that brings it. Fails instead under LAMFIN_REQUIRE_ALL=1.
skip_platform() {
    if [ "${LAMFIN_REQUIRE_ALL:-0}" = 1 ]; then
        echo "FAIL: the FMUs have no $1 binary: $2 (LAMFIN_REQUIRE_ALL=1: nothing may be skipped)" >&2
        exit 1
    fi
    echo "SKIP: the tests of the FMU's $1 binary: fmu-build left it out: $2"
    noted_skip "the tests of the FMU's $1 binary"
}
