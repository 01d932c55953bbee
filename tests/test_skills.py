import pytest

from errandbot.skills import SkillFileError, SkillLibrary


def test_builtin_library_has_the_paper_skills():
    lib = SkillLibrary.builtin()
    for name in ["go_to", "pick", "place", "pass", "buy", "open", "say", "find"]:
        assert name in lib
    buy = lib.get("buy")
    assert buy.param("item").expand is not None
    assert "price" in buy.param("item").expand.keys
    pick = lib.get("pick").param("object").expand
    assert pick is not None and pick.open
    expected = "List every drink you can see, with its name and a short description."
    assert pick.render_prompt("drink") == expected


def test_yaml_syntax_error_names_file_and_line(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text("skills:\n  - name: go\n    verb: [Go\n")
    with pytest.raises(SkillFileError) as exc:
        SkillLibrary.load(bad)
    assert str(exc.value).startswith(f"{bad}:")
    assert "YAML error" in str(exc.value)


def test_schema_error_names_the_line_of_the_entry(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text(
        "skills:\n"
        "  - name: go\n"
        "    verb: Go\n"
        "    description: move\n"
        "    eus: go\n"
        "    robot: navigate\n"
        "    params: [{name: place, kind: planet}]\n"
        "    phrases: ['go to {place}']\n"
    )
    with pytest.raises(SkillFileError) as exc:
        SkillLibrary.load(bad)
    assert f"{bad}:7:" in str(exc.value)


def test_phrase_with_unknown_slot_is_refused():
    text = (
        "skills:\n  - name: go\n    verb: Go\n    description: move\n    eus: go\n"
        "    robot: navigate\n    phrases: ['go to {where}']\n"
    )
    with pytest.raises(SkillFileError, match="unknown parameter"):
        SkillLibrary.parse(text, "x.yaml")


def test_missing_file(tmp_path):
    with pytest.raises(SkillFileError, match="cannot read"):
        SkillLibrary.load(tmp_path / "nope.yaml")
