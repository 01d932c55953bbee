import pytest

from errandbot.template import Template, TemplateError, is_variable, var_name, variables_in


def test_parse_variables_in_order():
    t = Template.parse("Go to the Subway and buy @food@ and @drink@, then @food@ again.")
    assert t.variables == ("food", "drink")


def test_names_allow_digits_underscore_dash():
    assert Template.parse("Pick @cold_drink-2@").variables == ("cold_drink-2",)


def test_email_address_is_plain_text():
    t = Template.parse("Tell tanaka@jsk.imi.i.u-tokyo.ac.jp that lunch is ready")
    assert t.variables == ()


def test_unclosed_variable_reports_column():
    with pytest.raises(TemplateError) as exc:
        Template.parse("Go to the fridge and give me @drink")
    assert exc.value.column == 30
    assert "column 30" in str(exc.value)
    assert "@drink" in str(exc.value)


def test_unclosed_variable_in_the_middle():
    with pytest.raises(TemplateError):
        Template.parse("Buy @food and come back")


def test_render_binds_and_keeps_unbound():
    t = Template.parse("Buy @food@ and @drink@")
    assert t.render({"food": "Chili Chicken"}) == "Buy Chili Chicken and @drink@"


def test_helpers():
    assert variables_in("Go to the @user@ with @drink@") == ["user", "drink"]
    assert is_variable("@drink@") and not is_variable("the @drink@")
    assert var_name("@food@") == "food"


@pytest.mark.parametrize("text,why", [
    ("", "empty instruction"),
    ("Go to the Subway " * 40, "at most 500"),
    ("Go to the \x1b[31mSubway\x1b[0m", "control characters"),
    (" ".join(f"@v{i}@" for i in range(9)), "at most 8"),
    ("Give @a@@b@ to me", "nothing between them"),
])
def test_one_check_for_every_instruction(text: str, why: str) -> None:
    from errandbot.errors import InputError
    from errandbot.template import checked_instruction

    with pytest.raises(InputError, match=why):
        checked_instruction(text)


def test_a_message_on_several_lines_is_one_instruction() -> None:
    from errandbot.template import checked_instruction

    assert checked_instruction("Could you:\n- grab @drink@ from the fridge\n- bring it to me\n") \
        == "Could you: grab @drink@ from the fridge; bring it to me"
    assert checked_instruction("Go to the fridge.\r\n\tBring me @drink@") == \
        "Go to the fridge. Bring me @drink@"


def test_a_plain_instruction_passes_the_check() -> None:
    from errandbot.template import checked_instruction

    assert checked_instruction("  Go to the fridge and give me @drink@. ") == \
        "Go to the fridge and give me @drink@."
