// The session's optional `vehicle` and `mission` blocks (schema_version 2, FORMAT.md), read and
// written through the options' own field descriptions, so their keys, types and ranges are those
// of VehicleOptions and MissionOptions, and the `geodetic_origin` block (a scenario has one too).
// Internal to the session module and the simulator.
#pragma once

#include "engine/session/json_reader.h"
#include "engine/session/session.h"

namespace perch::session_internal {

// Reads doc's `vehicle` and `mission` blocks (schema 2) or its `suggested_interest_point_m`
// (schema 1) into the session; every problem goes to the reader.
void ReadVehicleAndMission(JsonReader& r, const Json& doc, long long schema_version, Session* s);
// Reads doc's optional `geodetic_origin` block (a session's, a scenario's); problems go to the
// reader, and `*origin` is set only when the block is there and whole.
void ReadGeodeticOrigin(JsonReader& r, const Json& doc, std::optional<GeodeticOrigin>* origin);
// Adds `geodetic_origin` to the document when there is one.
void WriteGeodeticOrigin(const std::optional<GeodeticOrigin>& origin, Json* doc);
// Adds the blocks the session has to its JSON document.
void WriteVehicleAndMission(const Session& s, Json* doc);

}  // namespace perch::session_internal
