#include "guard.hpp"

extern "C" {

DENER_API const char* dener_version(void) { return DENER_VERSION; }

DENER_API int32_t dener_abi_version(void) { return DENER_ABI_VERSION; }

DENER_API const char* dener_last_error(void) { return dener::capi::LastError::get(); }

DENER_API const char* dener_status_name(dener_status status) {
  switch (status) {
    case DENER_OK: return "DENER_OK";
    case DENER_ERR_INVALID_ARGUMENT: return "DENER_ERR_INVALID_ARGUMENT";
    case DENER_ERR_NULL_POINTER: return "DENER_ERR_NULL_POINTER";
    case DENER_ERR_BUFFER_TOO_SMALL: return "DENER_ERR_BUFFER_TOO_SMALL";
    case DENER_ERR_STRUCT_SIZE: return "DENER_ERR_STRUCT_SIZE";
    case DENER_ERR_OUT_OF_MEMORY: return "DENER_ERR_OUT_OF_MEMORY";
    case DENER_ERR_IO: return "DENER_ERR_IO";
    case DENER_ERR_FORMAT: return "DENER_ERR_FORMAT";
    case DENER_ERR_STATE: return "DENER_ERR_STATE";
    case DENER_ERR_INTERNAL: return "DENER_ERR_INTERNAL";
    default: return "DENER_ERR_UNKNOWN";
  }
}

}  // extern "C"
