"""Pass/fail bookkeeping shared by the python read-back tests.

check(cond, what) records one check (and prints FAIL lines); run_checks(main) calls main, records an
exception as a failure, prints 'N passed, N failed' (what ctest matches) and exits 1 on failure.
"""
import sys

failures = []
passed = 0


def check(cond, what):
    global passed
    if cond:
        passed += 1
    else:
        failures.append(what)
        print("FAIL:", what)


def run_checks(main):
    try:
        main()
    except Exception as e:  # an unreadable file is a failure, reported as such
        failures.append("exception: %r" % (e,))
        print("FAIL: exception", repr(e))
    print("%d passed, %d failed" % (passed, len(failures)))
    sys.exit(1 if failures else 0)
