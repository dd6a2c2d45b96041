// The session's optional `vehicle` and `mission` blocks (schema_version 2, FORMAT.md), read and
// written through the options' own field descriptions, so their keys, types and ranges are those
// of VehicleOptions and MissionOptions. Internal to the session module.
#pragma once

#include "engine/session/json_reader.h"
#include "engine/session/session.h"

namespace perch::session_internal {

// Reads doc's `vehicle` and `mission` blocks (schema 2) or its `suggested_interest_point_m`
// (schema 1) into the session; every problem goes to the reader.
void ReadVehicleAndMission(JsonReader& r, const Json& doc, long long schema_version, Session* s);
// Adds the blocks the session has to its JSON document.
void WriteVehicleAndMission(const Session& s, Json* doc);

}  // namespace perch::session_internal
