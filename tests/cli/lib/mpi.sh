# mpirun_2 ARGS...: `mpirun -np 2 ARGS` as root on a machine with fewer slots than ranks. Under
# AddressSanitizer (ASAN_OPTIONS set, as scripts/test-all.sh --sanitize does) malloc's stacks are
# unwound in full, so that tests/sanitize/lsan.supp recognises the memory Open MPI's own libraries never
# free: the fast unwinder stops at their first frame, which lies in a component already unloaded.
mpirun_2() {
  OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMPI_MCA_rmaps_base_oversubscribe=1 \
    ASAN_OPTIONS=${ASAN_OPTIONS:+$ASAN_OPTIONS:fast_unwind_on_malloc=0} mpirun -np 2 "$@"
}
