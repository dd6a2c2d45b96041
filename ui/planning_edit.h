// An edit of the planning options (the objective panel's) as one undoable command on the
// workspace's undo stack. Consecutive edits of the same field within kMergeMs merge (a spin box
// stepped five times is one undo); undo and redo apply the options through `apply`, which
// re-plans as any edit does.
#pragma once

#include <functional>

#include <QElapsedTimer>
#include <QUndoCommand>

#include "engine/planning/planning_options.h"

namespace perch::ui {

class PlanningEditCommand : public QUndoCommand {
 public:
  static constexpr int kMergeMs = 1000;
  using Apply = std::function<void(const PlanningOptions&)>;

  PlanningEditCommand(const PlanningOptions& before, const PlanningOptions& after, const QString& what, Apply apply);

  void undo() override { apply_(before_); }
  void redo() override { apply_(after_); }
  int id() const override { return kId; }
  bool mergeWith(const QUndoCommand* other) override;

 private:
  static constexpr int kId = 0x504c414e;  // "PLAN"
  PlanningOptions before_, after_;
  Apply apply_;
  QElapsedTimer made_;
};

}  // namespace perch::ui
