// Shared by the kernel-tier tests: skip when the virtual devices are absent, except inside the
// tier's own guest (VISTA_KERNEL_GUEST=1), where a missing device means the tier is broken.
#pragma once

#include <gtest/gtest.h>

#include <cstdlib>

#define VISTA_REQUIRE_KERNEL_DEVICE(present, what)                                      \
  do {                                                                                  \
    if (!(present)) {                                                                   \
      if (std::getenv("VISTA_KERNEL_GUEST")) FAIL() << what << " missing in the guest"; \
      GTEST_SKIP() << what << " missing: run through tests/kernel/run_kernel_tier.sh";  \
    }                                                                                   \
  } while (0)
