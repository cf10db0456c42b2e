// The model file: one JSON document per trained network, weights and
// normalisation together, versioned (docs/ANN.md describes every field).
//
//   { "format": "stabnet-ann-model", "version": 1, "role": "identifier" | "controller",
//     "network": { "layers": [6, 10, 1], "hidden_activation": "tanh",
//                  "output_activation": "linear", "weights": [...] },
//     "identifier": {...} | "controller": {...}, "training": {...free-form record...} }
//
// Loading checks every field and names the file and the field that is wrong.
#pragma once

#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>

#include "stabilizers/ann/identifier_training.h"
#include "stabilizers/ann/narx_identifier.h"
#include "stabilizers/ann/neural_controller.h"

namespace stabnet::stabilizers::ann {

constexpr const char* kModelFormat = "stabnet-ann-model";
constexpr int kModelVersion = 1;
// Version 2 adds the identifier's channels, increments and increment scales
// (written only for identifiers that use them) and the controller's speed
// washout (written only for a controller that has one).
constexpr int kModelVersion2 = 2;
// Version 3 adds the controller's power input (written only for a
// controller that has one: a version-2 reader would run it without).
constexpr int kModelVersionLatest = 3;

class ModelFileError : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

nlohmann::json toJson(const NarxIdentifier& identifier, const nlohmann::json& training = nlohmann::json::object());
nlohmann::json toJson(const NeuralController& controller, const nlohmann::json& training = nlohmann::json::object());
// `source` names the document in errors (a path, "model from service X").
NarxIdentifier identifierFromJson(const nlohmann::json& j, const std::string& source);
NeuralController controllerFromJson(const nlohmann::json& j, const std::string& source);

// Identifier training settings and report, as JSON: a training job's
// settings (services' training_job topic) and the identifier's training record.
nlohmann::json toJson(const IdentifierTrainingSettings& settings);
IdentifierTrainingSettings identifierSettingsFromJson(const nlohmann::json& j, const std::string& source);
nlohmann::json toJson(const PredictionError& e);
nlohmann::json trainingRecord(const IdentifierTrainingReport& report, std::uint64_t seed);

void saveModel(const std::string& path, const nlohmann::json& model);  // writes path.tmp, then renames
nlohmann::json readModel(const std::string& path);                     // throws ModelFileError with the path
NarxIdentifier loadIdentifier(const std::string& path);
NeuralController loadController(const std::string& path);

// A model directory holds identifier.json and controller.json.
struct AnnModel {
    NarxIdentifier identifier;
    NeuralController controller;
};
AnnModel loadModelDirectory(const std::string& dir);

}  // namespace stabnet::stabilizers::ann
