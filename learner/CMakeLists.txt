# col_learner: the neural-network library (learner/nn), the CoL family of
# actor-critic learners (learner/col) and DAPG (learner/dapg). Eigen stays inside these sources and
# learner/nn/{mlp,adam,snapshot}.h; actors include only learner/nn/policy.h.
option(COL_NATIVE_ARCH "Compile the learner for the build machine's CPU (-march=native)" ON)
# The CPU floor of a portable build (COL_NATIVE_ARCH=OFF: images, binaries copied to other
# hosts). x86-64-v3 = AVX2 + FMA + BMI2 (Intel Haswell 2013+, AMD Zen 1 2017+): the learner's
# Eigen products keep their 256-bit FMA kernels (docs/performance.md, Portable build). Empty:
# the compiler's default (x86-64, SSE2 only), for older CPUs, at a cost in update rate.
set(COL_PORTABLE_ARCH "x86-64-v3" CACHE STRING
    "-march of a portable build (COL_NATIVE_ARCH=OFF) on x86-64; empty for the compiler's default")
find_package(OpenMP COMPONENTS CXX)

add_library(col_learner STATIC
  nn/activation.cc
  nn/adam.cc
  nn/finite.cc
  nn/mlp.cc
  nn/policy.cc
  nn/snapshot.cc
  col/config.cc
  col/col_learner.cc
  col/losses.cc
  dapg/config.cc
  dapg/conjugate_gradient.cc
  dapg/dapg_learner.cc
  dapg/fisher_vector_product.cc
  dapg/gae.cc
  dapg/gaussian_policy.cc
  dapg/npg.cc
  dapg/on_policy_episodes.cc
  dapg/value_baseline.cc
  tools/bench_update.cc)
target_link_libraries(col_learner PUBLIC col_base col_proto col_core Eigen3::Eigen)
# PUBLIC: every translation unit that includes Eigen through the learner's
# headers must agree on SIMD width and alignment.
if(COL_NATIVE_ARCH)
  # With -march=native GCC 12 reports false positives: (maybe-)uninitialized inside
  # its own AVX-512 intrinsics (_mm512_undefined_ps, GCC PR105593), and restrict in
  # std::string concatenation (GCC PR105651).
  target_compile_options(col_learner PUBLIC -march=native)
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
    target_compile_options(col_learner PUBLIC
      -Wno-uninitialized -Wno-maybe-uninitialized -Wno-restrict)
  endif()
elseif(COL_PORTABLE_ARCH AND CMAKE_SYSTEM_PROCESSOR MATCHES "^(x86_64|AMD64|amd64)$")
  # No warning is switched off here: the portable build is the one CI compiles with every
  # warning an error (the std::string code PR105651 trips on is written around it).
  target_compile_options(col_learner PUBLIC -march=${COL_PORTABLE_ARCH})
endif()
# Eigen's matrix products take their packing buffers from the stack up to this
# size instead of malloc/free per product (which trimmed and regrew the heap on
# every update). PUBLIC: all users of the learner's Eigen headers must agree.
target_compile_definitions(col_learner PUBLIC EIGEN_STACK_ALLOCATION_LIMIT=1048576)
if(OpenMP_CXX_FOUND)
  # Lets Eigen's matrix products use CoLConfig::threads > 1.
  target_link_libraries(col_learner PUBLIC OpenMP::OpenMP_CXX)
endif()
col_warnings(col_learner)

# col_train_lib: the Learner role (learner/learner.h) and what every process of a
# run shares: the TrainConfig and its flags, the run's files, the progress line.
# Sees no other role: the replay and the actors come in through idl/core's clients.
add_library(col_train_lib STATIC
  learner.cc
  train/metrics.cc
  train/progress.cc
  train/train_config.cc
  train/train_command.cc)
target_link_libraries(col_train_lib PUBLIC col_learner col_core col_envsim col_files CLI11::CLI11)
col_warnings(col_train_lib)

# col-learner: the learner process of a distributed run.
add_library(col_learner_service STATIC service/learner_service.cc service/weights_hold.cc)
target_link_libraries(col_learner_service PUBLIC col_train_lib col_dds_clients)
col_warnings(col_learner_service)
add_executable(col-learner tools/col_learner_main.cc ${COL_ASAN_OPTIONS_SRC})
target_link_libraries(col-learner PRIVATE col_learner_service CLI11::CLI11)
col_warnings(col-learner)
