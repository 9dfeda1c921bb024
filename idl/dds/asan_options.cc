// Under AddressSanitizer (preset asan), Debian's libfastrtps 2.9.1 reports a
// new-delete-type-mismatch inside its own RTPSReader destructor whenever a
// DataReader is deleted (not in col code: the frames are all libfastrtps). This
// hook, read by ASan at start-up, turns that one check off for the DDS test
// binaries that include this file (tests/dds, col-dds-bench; any binary that
// deletes DDS Readers under ASan) so every other ASan check still runs. Without
// ASan it is unused. Not part of col_dds: a static library would drop it.
extern "C" const char* __asan_default_options();
extern "C" const char* __asan_default_options() { return "new_delete_type_mismatch=0"; }
