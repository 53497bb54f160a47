// The sanitizer runtimes' default options, compiled into every executable of a
// TWOPASS_SANITIZE build (CMakeLists.txt) and nowhere else: every test program, and the
// `twopass` that the command-line tests spawn, stops at the first finding. $ASAN_OPTIONS,
// $UBSAN_OPTIONS and $LSAN_OPTIONS still override them for a run by hand.
//
// exitcode=23: a finding must not look like one of twopass's own exit codes (0 success, 1 bad
// input, 2 system error, 3 interrupted); the sanitizers' default, 1, would let a crash in a
// bad-input test pass.

extern "C" {

const char* __asan_default_options() {
  return "halt_on_error=1:detect_leaks=1:exitcode=23:check_initialization_order=1:strict_init_order=1";
}

const char* __ubsan_default_options() { return "halt_on_error=1:print_stacktrace=1:exitcode=23"; }

// print_suppressions=0: the count of suppressed leaks at exit would break `--quiet`.
const char* __lsan_default_options() { return "print_suppressions=0"; }

// Leaks in third-party libraries only, each with its reason.
//
// oneTBB 2021.8 (Debian 12), tbb::detail::r1::observe: the 40-byte observer_proxy that
// observe(true) allocates for a task_scheduler_observer (core/flush_to_zero.h, one per camera
// render). observe(false) leaves the proxy to the thread that still holds it as the last
// observer it notified (oneTBB's observer_proxy.cpp); the next render's observer frees it, but
// the last one is never freed before the process exits. Measured: one block per process,
// whether test_path_tracer runs 1 test or all 24.
//
// OpenImageIO 2.4 (Debian 12), PNGInput::PngReadCallback: on a read past the end of a PNG
// (a truncated file) it builds its error message with geterror(), a std::string, then calls
// png_error, which longjmps out past that string's destructor: 31 bytes or so per truncated
// PNG read. The fast unwinder stops inside OIIO (built without frame pointers), at geterror,
// so that is the frame named: the string geterror returns is otherwise owned by its caller, so
// no code of ours can leak it. Found by tests/fuzz/fuzz_image; input and test:
// tests/image/data/truncated.png, ImageReadLimits.ATruncatedPngIsBadInput.
const char* __lsan_default_suppressions() {
  return "leak:tbb::detail::r1::observe\n"
         "leak:OpenImageIO_v2_4::ImageInput::geterror\n";
}

}  // extern "C"
