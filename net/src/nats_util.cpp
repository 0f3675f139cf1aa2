#include "nats_util.h"

#include <cstring>

namespace avateer::net::detail {

Error nats_error(natsStatus status, std::string source, const std::string& action) {
  ErrorKind kind = ErrorKind::kIo;
  switch (status) {
    case NATS_MAX_PAYLOAD: kind = ErrorKind::kTooLarge; break;
    case NATS_INVALID_ARG:
    case NATS_INVALID_SUBJECT:
    case NATS_INVALID_QUEUE_NAME:
    case NATS_INVALID_TIMEOUT: kind = ErrorKind::kInvalid; break;
    default: break;
  }
  std::string what = action + ": " + natsStatus_GetText(status);
  natsStatus last = NATS_OK;
  const char* detail = nats_GetLastError(&last);
  if (last == status && detail != nullptr && *detail != '\0' && std::strcmp(detail, natsStatus_GetText(status)) != 0) {
    what += " (";
    what += detail;
    what += ")";
  }
  return Error(kind, std::move(source), "", std::move(what));
}

}  // namespace avateer::net::detail
