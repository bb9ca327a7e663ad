#pragma once
// Debian's Driver/OniDriverAPI.h expects XnLib's allocation macros (its ONI_EXPORT_DRIVER uses them); the
// virtual camera does not link XnLib, so plain new/delete stand in.
#ifndef XN_NEW
#define XN_NEW(type, ...) new type(__VA_ARGS__)
#endif
#ifndef XN_DELETE
#define XN_DELETE(p) delete (p)
#endif

#include <Driver/OniDriverAPI.h>
