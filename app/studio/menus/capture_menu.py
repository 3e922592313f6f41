"""The Capture menu: planting (contacts, per-limb switches, holds) and re-keying a capture.

Every command is one undo step through the document:

- **Plant contacts** (Ctrl+Shift+P, checkable): every plant on or off
  (``planting.with_enabled``);
- **Planted limbs**: one switch per limb with detected contacts (``planting.with_limb``);
- **Hold selected limb...** (Ctrl+Shift+H): the selected object's limb stays where the
  unemphasised motion has it from frame A to frame B (``planting.with_holds``);
- **Remove hold**: one hold, or all of them;
- **Re-key capture...** (Ctrl+Shift+K): new keys from the capture with a chosen keys
  mode and density (``engine.capture.keying.rekey``); undo restores the old keys;
- **Clip loops** (checkable): the clip loops or plays once (``Motion.loop``; keys and
  emphasis wrap around the seam, ``docs/method.md``), for any motion.

The dialogs' questions go through module-level functions (:func:`ask_hold`,
:func:`ask_rekey_mode`) so tests can answer them without modal dialogs.
"""

from __future__ import annotations

from PySide6.QtGui import QAction, QKeySequence
from PySide6.QtWidgets import (
    QComboBox,
    QDialog,
    QDialogButtonBox,
    QDoubleSpinBox,
    QFormLayout,
    QMenu,
    QWidget,
)

from app.studio.document import prepared_session
from app.studio.io_worker import io_runner
from app.studio.menus.window import MenuWindow
from engine.capture.key_extraction import KeySpec
from engine.errors import EmphasisError
from engine.incremental.session import EditSession
from engine.method.explain import number
from engine.model.motion import Motion
from engine.model.planting import Hold, Planting


class HoldDialog(QDialog):
    """Asks which limb to hold and from which frame to which."""

    def __init__(self, parent: QWidget | None, objects: list[str], first: float, last: float,
                 start: float, end: float) -> None:
        super().__init__(parent)
        self.setWindowTitle("Hold limb")
        self.setObjectName("hold_dialog")
        form = QFormLayout(self)
        self.effector = QComboBox(self)
        self.effector.setObjectName("hold_object")
        self.effector.addItems(objects)
        self.effector.setToolTip("the object whose far end stays put (a foot, a hand)")
        form.addRow("Object:", self.effector)
        self.start = QDoubleSpinBox(self)
        self.end = QDoubleSpinBox(self)
        for box, value, name in ((self.start, start, "hold_from"), (self.end, end, "hold_to")):
            box.setObjectName(name)
            box.setDecimals(0)
            box.setRange(first, last)
            box.setValue(value)
        form.addRow("From frame:", self.start)
        form.addRow("To frame:", self.end)
        buttons = QDialogButtonBox(QDialogButtonBox.StandardButton.Ok
                                   | QDialogButtonBox.StandardButton.Cancel, parent=self)
        buttons.accepted.connect(self.accept)
        buttons.rejected.connect(self.reject)
        form.addRow(buttons)

    def hold(self) -> Hold:
        """The hold asked for (from and to swapped if given the wrong way round)."""
        a, b = float(self.start.value()), float(self.end.value())
        return Hold(self.effector.currentText(), min(a, b), max(a, b))


def ask_hold(parent: QWidget, objects: list[str], first: float, last: float,
             start: float, end: float) -> Hold | None:
    """Show :class:`HoldDialog`; None when cancelled."""
    dialog = HoldDialog(parent, objects, first, last, start, end)
    return dialog.hold() if dialog.exec() == QDialog.DialogCode.Accepted else None


def ask_rekey_mode(parent: QWidget, initial: KeySpec, frames: int) -> KeySpec | None:
    """The keys mode to re-key with (the import dialog, titled for re-keying); None when cancelled."""
    from app.studio.menus.mocap_actions import ask_keys_mode  # the BVH readers load slowly

    return ask_keys_mode(parent, "Re-key capture", initial, frames)


class CaptureMenu:
    """The Capture menu of one main window (see the module docstring)."""

    def __init__(self, window: MenuWindow) -> None:
        self.window = window
        #: The parent of the menu's actions, submenus and dialogs.
        self.parent_widget = widget = window.window()
        self.document = window.document
        #: The keys mode the dialog proposes: the last one used.
        self.last_spec = KeySpec("poses")
        self.menu = QMenu("&Capture", widget)
        self.menu.setObjectName("capture_menu")
        self.plant_action = QAction("&Plant contacts", widget)
        self.plant_action.setObjectName("plant_contacts")
        self.plant_action.setCheckable(True)
        self.plant_action.setShortcut(QKeySequence("Ctrl+Shift+P"))
        self.plant_action.toggled.connect(self.set_planting_enabled)
        self.limbs_menu = QMenu("Planted &limbs", widget)
        self.limbs_menu.aboutToShow.connect(self.fill_limbs)
        self.hold_action = QAction("&Hold selected limb\N{HORIZONTAL ELLIPSIS}", widget)
        self.hold_action.setObjectName("hold_limb")
        self.hold_action.setShortcut(QKeySequence("Ctrl+Shift+H"))
        self.hold_action.triggered.connect(lambda _checked=False: self.run_hold())
        self.remove_menu = QMenu("&Remove hold", widget)
        self.remove_menu.aboutToShow.connect(self.fill_holds)
        self.rekey_action = QAction("Re-&key capture\N{HORIZONTAL ELLIPSIS}", widget)
        self.rekey_action.setObjectName("rekey_capture")
        self.rekey_action.setShortcut(QKeySequence("Ctrl+Shift+K"))
        self.rekey_action.triggered.connect(lambda _checked=False: self.run_rekey())
        self.menu.addAction(self.plant_action)
        self.menu.addMenu(self.limbs_menu)
        self.menu.addAction(self.hold_action)
        self.menu.addMenu(self.remove_menu)
        self.menu.addSeparator()
        self.menu.addAction(self.rekey_action)
        self.loop_action = QAction("Clip &loops (keys and emphasis wrap around)", widget)
        self.loop_action.setObjectName("clip_loops")
        self.loop_action.setCheckable(True)
        self.loop_action.setToolTip("The last frame is the first again: no start at the first key, no stop "
                                    "at the last, and the emphasised clip still loops")
        self.loop_action.toggled.connect(self.set_loop)
        self.menu.addSeparator()
        self.menu.addAction(self.loop_action)
        # Follows undo steps and new documents (planting changes only through them).
        self.document.undo_stack.indexChanged.connect(lambda _i: self.sync())
        self.document.replaced.connect(self.sync)
        self.sync()

    # -- state ----------------------------------------------------------------------------
    def contact_limbs(self) -> list[str]:
        """The limbs with detected contacts, in the capture's order."""
        capture = self.document.motion.capture
        return list(capture.contacts) if capture is not None else []

    def sync(self) -> None:
        """Menu state from the document: the planting switch, what can be done."""
        motion = self.document.motion
        self.plant_action.blockSignals(True)
        self.plant_action.setChecked(motion.planting.enabled)
        self.plant_action.blockSignals(False)
        self.loop_action.blockSignals(True)
        self.loop_action.setChecked(motion.loop)
        self.loop_action.blockSignals(False)
        self.limbs_menu.setEnabled(bool(self.contact_limbs()))
        self.remove_menu.setEnabled(bool(motion.planting.holds))
        self.rekey_action.setEnabled(motion.capture is not None)

    def fill_limbs(self) -> None:
        """Planted limbs' items, one checkable per contact limb (when the submenu opens)."""
        self.limbs_menu.clear()
        planting = self.document.motion.planting
        for name in self.contact_limbs():
            action = self.limbs_menu.addAction(name)
            action.setCheckable(True)
            action.setChecked(name not in planting.off)
            action.toggled.connect(lambda on, name=name: self.set_limb_planted(name, on))

    def fill_holds(self) -> None:
        """Remove hold's items, one per hold and All holds (when the submenu opens)."""
        self.remove_menu.clear()
        holds = self.document.motion.planting.holds
        for index, hold in enumerate(holds):
            text = f"{hold.effector}, frames {number(hold.start)} to {number(hold.end)}"
            self.remove_menu.addAction(text).triggered.connect(
                lambda _checked=False, index=index: self.remove_hold(index))
        if holds:
            self.remove_menu.addSeparator()
            every = self.remove_menu.addAction("All holds")
            every.triggered.connect(lambda _checked=False: self.remove_holds())

    # -- commands (each one undo step) -------------------------------------------------
    def _apply_planting(self, planting: Planting, label: str) -> None:
        motion = self.document.motion
        if planting != motion.planting:
            self.document.apply(motion.with_planting(planting), label)

    def set_planting_enabled(self, enabled: bool) -> None:
        """Plant contacts and holds, or none of them."""
        planting = self.document.motion.planting.with_enabled(bool(enabled))
        self._apply_planting(planting, "Plant contacts" if enabled else "Stop planting contacts")

    def set_loop(self, loop: bool) -> None:
        """The clip loops, or plays once (``Motion.loop``): one undo step."""
        motion = self.document.motion
        if bool(loop) != motion.loop:
            self.document.apply(motion.with_loop(bool(loop)), "Clip loops" if loop else "Clip plays once")

    def set_limb_planted(self, effector: str, planted: bool) -> None:
        """Plant ``effector``'s detected contacts, or not."""
        planting = self.document.motion.planting.with_limb(effector, bool(planted))
        self._apply_planting(planting, f"{'Plant' if planted else 'Release'} {effector}")

    def add_hold(self, hold: Hold) -> bool:
        """Hold a limb (refused with a message when no limb chain lies above the object)."""
        from engine.capture.contacts import limb_chain

        motion = self.document.motion
        try:
            limb_chain(motion.skeleton, hold.effector)
        except EmphasisError as exc:
            self.window.show_error("Cannot hold limb", str(exc))
            return False
        planting = motion.planting.with_holds([*motion.planting.holds, hold])
        label = f"Hold {hold.effector} from {number(hold.start)} to {number(hold.end)}"
        self._apply_planting(planting, label)
        return True

    def remove_hold(self, index: int) -> None:
        """Remove hold ``index`` (in ``planting.holds`` order)."""
        holds = list(self.document.motion.planting.holds)
        hold = holds.pop(index)
        self._apply_planting(self.document.motion.planting.with_holds(holds),
                             f"Remove hold on {hold.effector}")

    def remove_holds(self) -> None:
        """Remove every hold."""
        self._apply_planting(self.document.motion.planting.with_holds([]), "Remove all holds")

    def run_hold(self) -> bool:
        """Capture > Hold selected limb: ask for the frames (and the object), then hold."""
        motion = self.document.motion
        names = list(motion.skeleton.names)
        chosen = [n for n in names if n in set(self.document.selected)]
        if not chosen:
            self.window.statusBar().showMessage("select the object to hold in the skeleton tree", 6000)
            return False
        first, last = motion.frame_range()
        start = min(max(float(self.window.playhead.frame), first), last)
        end = min(start + round(motion.fps / 2.0), last)
        hold = ask_hold(self.parent_widget, chosen, first, last, start, end)
        return False if hold is None else self.add_hold(hold)

    def rekey(self, spec: KeySpec, wait: bool = False) -> bool:
        """Re-key the capture with ``spec`` on a worker thread (:mod:`app.studio.io_worker`):
        one undo step once done (undo restores the old keys). The worker re-keys a snapshot of
        the motion; when the motion changed meanwhile, the new one is re-keyed instead. Returns
        whether the re-key started (or, with ``wait``, whether it was applied)."""
        runner = io_runner(self.window)
        if runner.busy("read"):
            self.window.statusBar().showMessage(f"still {runner.labels()[0]}", 6000)
            return False
        applied: list[bool] = []
        document = self.document

        def start(motion: Motion) -> None:
            def work() -> tuple[Motion, EditSession]:
                # Imported here, on the worker: the first re-key compiles the keying modules
                # where there is no bytecode cache (each a few ms), not on the GUI thread.
                from engine.capture.keying import rekey

                new = rekey(motion, spec)
                return new, prepared_session(new)  # its emphasis too, off the GUI thread

            def done(keyed: tuple[Motion, EditSession]) -> None:
                if document.motion is not motion:
                    start(document.motion)  # edited meanwhile: re-key what is there now
                    return
                new = keyed[0]
                self.last_spec = spec
                document.apply(new, f"Re-key capture ({spec})", keyed[1])
                keys = sum(len(c) for c in new.rotations.values())
                self.window.statusBar().showMessage(f"re-keyed with {spec}: {keys} keys", 8000)
                applied.append(True)

            def failed(exc: BaseException) -> None:
                self.window.show_error("Cannot re-key", str(exc) if isinstance(exc, EmphasisError)
                                       else f"unexpected error: {exc!r}")

            runner.run(f"re-keying with {spec}\N{HORIZONTAL ELLIPSIS}", work, done, failed)

        start(document.motion)
        if wait:
            runner.wait("read")
        return bool(applied) if wait else True

    def run_rekey(self, wait: bool = False) -> bool:
        """Capture > Re-key capture: ask for the keys mode, then re-key (see :meth:`rekey`)."""
        capture = self.document.motion.capture
        if capture is None:
            self.window.show_error("Cannot re-key", "only motion capture can be re-keyed: "
                                   "this motion has no capture")
            return False
        spec = ask_rekey_mode(self.parent_widget, self.last_spec, int(len(capture.frames)))
        return False if spec is None else self.rekey(spec, wait)


__all__ = ["CaptureMenu", "HoldDialog", "ask_hold", "ask_rekey_mode"]
