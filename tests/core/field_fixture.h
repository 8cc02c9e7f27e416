#pragma once
// The SPL 2012 field, loaded once per call from the resources (HMANAGER_RESOURCES); a failed load
// fails the test that asked for it.
#include "hm/core/field_model.h"

#include <gtest/gtest.h>

namespace hmtest {

inline hm::FieldModel spl2012()
{
    auto f = hm::FieldModel::preset("spl2012");
    EXPECT_TRUE(f.ok()) << f.message();
    return *f;
}

} // namespace hmtest
