"""tree_view: the unicode tree with statuses, drawn again only when a status changes; colour on a TTY."""

from __future__ import annotations

import io

import py_trees

from vfgrasp_bt.app.tree_view import TreeView, render


def make_tree():
    Status = py_trees.common.Status
    running = py_trees.behaviours.StatusQueue("squeeze", queue=[Status.RUNNING, Status.RUNNING, Status.SUCCESS],
                                              eventually=Status.SUCCESS)
    root = py_trees.composites.Sequence("root", memory=True, children=[
        py_trees.behaviours.Success("sense"),
        py_trees.decorators.Retry("retry", running, num_failures=3)])
    return py_trees.trees.BehaviourTree(root), running


def test_render_shows_structure_status_and_running_feedback():
    bt, running = make_tree()
    bt.tick()
    running.feedback_message = "ifg1=0.4"
    assert render(bt.root) == ("[-] root [*]\n"
                               "├── --> sense [✓]\n"
                               "└── -^- retry [*] -- running [status: 0 failure from 3]\n"
                               "    └── --> squeeze [*] -- ifg1=0.4")
    assert "\x1b[33m[*]\x1b[0m" in render(bt.root, colour=True)


class Tty(io.StringIO):
    def isatty(self) -> bool:
        return True


def test_drawn_when_a_status_changes_colour_only_on_a_tty():
    bt, running = make_tree()
    out = io.StringIO()
    view = TreeView(out)
    bt.add_post_tick_handler(view)
    bt.tick()
    running.feedback_message = "changed"  # feedback alone does not redraw
    bt.tick()
    assert out.getvalue().count("[-] root") == 1 and "\x1b[" not in out.getvalue()
    bt.tick()  # the squeeze succeeds
    assert out.getvalue().count("[-] root") == 2 and out.getvalue().endswith("--> squeeze [✓]\n\n")
    tty = Tty()
    TreeView(tty)(bt)
    assert tty.getvalue().startswith("\x1b[H\x1b[J[-] root \x1b[32m[✓]\x1b[0m")
