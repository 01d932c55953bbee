"""One English lexicon for every part that reads what people say.

The parser, the compiler, recall's gist and the simulated robot all need to know the same small
facts about English: which words name a person ("my mother", "the waiter"), which are pronouns,
determiners or prepositions, how a polite request opens, which words negate or make a clause a
condition, and which common verbs no skill of a service robot covers. They live here, once, so
that "find my mother" is a person in the plan, in the compiled call and in the simulator alike.
Decision: plain word sets and a few regular expressions over them, written for English as people
speak it, not for any one command generator. Rejected alternative: a statistical tagger, which
the offline default cannot ship with its data, and whose mistakes would be harder to explain to
the person than a missing word is.
"""

from __future__ import annotations

import re

DETERMINERS = frozenset({"the", "a", "an", "some", "my", "your", "our", "his", "her", "their",
                         "this", "that", "these", "those", "any"})
"""Words that open a noun phrase and do not tell things apart."""

ARTICLES = frozenset({"the", "a", "an"})

FIRST_PERSON = frozenset({"me", "us", "myself", "ourselves"})
"""The person (or people) who asked: a delivery "to me" is to ``@user@``."""

SUBJECTS = frozenset({"i", "we", "you"})
"""Subjects that may open a clause before its verb ("I go to the kitchen", "you grab ...")."""

OBJECT_PRONOUNS = frozenset({"it", "this", "that", "one", "them", "these", "those", "some",
                             "it all", "them all", "this one", "that one", "both"})
PERSON_PRONOUNS = frozenset({"him", "her", "they", "them", "the person", "this person",
                             "that person"})

PERSON_NOUNS = frozenset(
    "person persons people human humans man woman men women guy guys lady ladies gentleman "
    "gentlemen someone somebody anyone anybody everyone everybody guest guests visitor visitors "
    "operator owner user child children kid kids boy boys girl girls baby friend friends "
    "father mother dad daddy mum mom mummy mommy parent parents sister brother son daughter wife "
    "husband grandmother grandfather grandma grandpa granny gran nan nana grandad granddad "
    "grandson granddaughter aunt uncle "
    "cousin nephew niece family partner boyfriend girlfriend roommate flatmate neighbour "
    "neighbor colleague colleagues coworker manager secretary assistant student students "
    "teacher professor doctor nurse patient postman mailman courier waiter waitress cashier "
    "clerk chef cook cleaner janitor receptionist guard customer customers staff intern "
    "engineer researcher lecturer host hostess plumber electrician physio physiotherapist "
    "carer caregiver driver builder technician repairman handyman gardener painter mechanic "
    "client vendor salesperson salesman saleswoman barista bartender waiters nurses doctors "
    "dentist pharmacist officer policeman policewoman firefighter neighbours visitors".split()
)
"""Nouns that name a person: a thing sought with one of these is a person, not an object."""

FEMALE = frozenset("mum mom mummy mommy mother grandma grandmother granny sister aunt wife "
                   "daughter girl woman lady niece girlfriend she her".split())
MALE = frozenset("dad daddy father grandpa grandfather brother uncle husband son boy man "
                 "nephew boyfriend he him".split())
"""Words that say whether a person is a woman or a man: "him" never means Mum."""

PERSON_DESCRIPTIONS = frozenset(
    "wearing waving sitting standing lying raising pointing dressed holding".split()
)
"""Words that describe a person by what they wear or do ("the man wearing a red shirt")."""

PERSON_WORDS = re.compile(
    r"\b(?:" + "|".join(sorted(PERSON_NOUNS | PERSON_DESCRIPTIONS, key=len, reverse=True))
    + r")\b",
    re.IGNORECASE,
)
"""Any person noun or description, as a pattern to search a phrase with."""

_ORDINALS = {"ground": 1, "first": 1, "second": 2, "third": 3, "fourth": 4, "fifth": 5,
             "sixth": 6, "seventh": 7, "eighth": 8, "ninth": 9, "tenth": 10}
FLOOR = re.compile(
    r"(?:^|\s+)(?:on|at|to)\s+(?:the\s+)?(?:(?P<word>ground|first|second|third|fourth|fifth|"
    r"sixth|seventh|eighth|ninth|tenth)|(?P<num>\d+)(?:st|nd|rd|th)?)\s+floor\b"
    r"|(?:^|\s+)(?:on|at)\s+(?P<short>\d+)\s*f\b",
    re.IGNORECASE,
)
"""A floor said after a place ("on the 3rd floor", "on 2F")."""


def floor_of(match: re.Match[str]) -> str:
    """The floor name a ``FLOOR`` match means, as world files name floors ("3F")."""
    if match["word"]:
        return f"{_ORDINALS[match['word'].lower()]}F"
    return f"{int(match['num'] or match['short'])}F"


ANY_ONE = frozenset({"the person", "someone", "somebody", "the one", "anyone", "anybody"})
"""Words for whoever is at a place ("whoever is at Inaba's desk"): a person found there, not
the one whose place it is."""

NOT_NAMES = frozenset(
    "I I'm I'll I'd I've It It's He He's She She's They They're We We're You You're There "
    "There's That That's This What What's Who Who's Where When How Why Then Now Today "
    "Tomorrow Tonight Yesterday Later Monday Tuesday Wednesday Thursday Friday Saturday Sunday "
    "Morning Afternoon Evening Please Thanks Sorry Actually Also And But So Ok Okay".split()
)
"""Capitalised words at the start of a sentence that are not anyone's name."""

TIME = re.compile(
    r"^(?:(?:later|tomorrow|tonight|this (?:morning|afternoon|evening)|in (?:an|a|\d+|one|two|"
    r"three|five|ten|fifteen|twenty|thirty|a few|half an) "
    r"(?:hour|hours|minutes?)|at (?:\d{1,2}(?::\d\d)?|one|two|three|four|five|six|seven|"
    r"eight|nine|ten|eleven|twelve|noon|midday)(?: ?[ap]m| o'clock)?|on (?:monday|tuesday|"
    r"wednesday|thursday|friday|saturday|sunday)|first thing(?: tomorrow)?)\b[,\s]*)"
    r"|[,\s]+(?:later|tomorrow|tonight|this (?:morning|afternoon|evening)|in (?:an|a|\d+|"
    r"one|two|three|five|ten|fifteen|twenty|thirty|a few|half an) "
    r"(?:hour|hours|minutes?)|at \d{1,2}(?::\d\d)? ?(?:[ap]m|o'clock)|on (?:monday|tuesday|"
    r"wednesday|thursday|friday|saturday|sunday)|at \d{1,2}:\d\d|at (?:\d{1,2}|noon|midday)|"
    r"(?:after|before|by|until|no "
    r"later than) (?:breakfast|lunch|dinner|supper|work|school|the meeting|noon|midday|"
    r"\d{1,2}(?::\d\d)?(?: ?[ap]m| o'clock)?|(?:one|two|three|four|five|six|seven|eight|"
    r"nine|ten|eleven|twelve)(?: ?[ap]m| o'clock)?))$",
    re.IGNORECASE,
)
"""A time the errand is for ("tomorrow, bring me ..."): the robot acts now, so it is not done."""

TEXT_SPEAK = {"frm": "from", "b4": "before", "ur": "your", "thru": "through", "sum": "some",
              "2day": "today", "2nite": "tonight", "tmrw": "tomorrow", "tmr": "tomorrow",
              "abt": "about", "w/": "with", "bc": "because", "cuz": "because", "coz": "because",
              "shes": "she's", "hes": "he's", "theyre": "they're", "youre": "you're",
              "im": "I'm", "ive": "I've", "dont": "don't", "cant": "can't", "wont": "won't",
              "isnt": "isn't", "arent": "aren't", "wasnt": "wasn't", "doesnt": "doesn't",
              "didnt": "didn't", "couldnt": "couldn't", "wouldnt": "wouldn't",
              "thats": "that's", "whats": "what's", "theres": "there's", "ppl": "people",
              "r": "are", "u": "you", "rn": "right now", "n": "and"}
"""Words as typed in a text message ("a latte frm the cafe", "shes in the garden"), and the
words they stand for."""

HONORIFICS = ("sensei", "san", "kun", "chan", "sama")
"""Japanese honorifics said after a name ("Inaba-sensei", "ken-kun")."""

TITLES = frozenset({"mr", "mrs", "ms", "miss", "mister", "dr", "prof", "professor", "sir",
                    "madam", "madame", "san", "sensei"})

TITLE = r"(?:(?i:professor|prof\.?|dr\.?|mr\.?|mrs\.?|ms\.?|miss)\s+)"
"""A title said before a name, in any case ("Professor Inaba", "dr. Lee"), as a pattern: one
spelling of it for every rule that reads a name, each adding its own "?"."""

PREPOSITIONS = ("in front of", "next to", "close to", "on top of", "out of", "inside of", "from",
                "into", "onto", "inside", "on", "in", "at", "to", "near", "by", "beside",
                "behind", "under", "towards", "toward", "around", "through", "across", "along",
                "off", "of", "for", "with")
"""Prepositions, longest first where one opens another."""

LOCATIVE = frozenset(p for p in PREPOSITIONS if p not in {"of", "for", "with"})
"""Prepositions that introduce a place."""

PARTICLES = frozenset({"on", "off", "up", "down", "out", "in", "over", "away", "back"})
"""Particles of phrasal verbs ("set it down", "hand it over", "take the milk out")."""

KIN_NAMES: dict[str, frozenset[str]] = {
    "grandma": frozenset({"gran", "granny", "nan", "nana", "nanna", "grandmother", "grandmom",
                          "grandmama", "granma"}),
    "grandpa": frozenset({"grandad", "granddad", "grandfather", "gramps", "grandpapa",
                          "granpa"}),
    "mum": frozenset({"mom", "mother", "mummy", "mommy", "ma", "mam"}),
    "dad": frozenset({"father", "daddy", "papa", "pa", "pop"}),
}
"""Other words for the same member of a family ("my gran" is the Grandma of the world)."""
KIN_WORDS = "|".join(sorted({w for k, v in KIN_NAMES.items() for w in (k, *v)}, key=len,
                            reverse=True))
"""Every family word of ``KIN_NAMES`` as a regex alternation, longest first."""


COMPOUND_PLACES = frozenset({
    "post office", "box office", "ticket office", "tax office", "registry office",
    "police station", "fire station", "train station", "railway station", "bus station",
    "petrol station", "gas station", "service station", "bus stop", "taxi rank", "car park",
    "parking lot", "swimming pool", "dog house", "tree house", "guest house", "green house",
    "coffee shop", "phone box", "post box", "letter box", "mail box",
})
"""English compounds that name another kind of place than their last word ("the post office"
is no office): the compiler never reads one by its head noun alone."""
PLACE_QUALIFIERS = frozenset({"downstairs", "upstairs", "nearby", "here", "there",
                              "over there", "next door", "outside", "inside"})
"""Words after a place that say where it is, not which it is ("the Subway downstairs")."""

POLITE_OPENERS = re.compile(
    r"^(?:please|kindly|pls|hey|hi|hello|ok|okay|so|um+|uh+|er+|well|right|alright|oh|now|"
    r"sorry to bother you(?: but)?|sorry(?= robot)|"
    r"robot|hey robot|dear robot|robot,? dear|dear|"
    r"(?:can|could|would|will|may|might) (?:you|u|ya)(?: please| pls| kindly| maybe| perhaps|"
    r" possibly)?"
    r"(?: go ahead and| be so kind as to| be kind enough to| possibly| mind| be able to|"
    r" be a dear and)?|"
    r"would you (?:mind|be able to|be so kind as to|be so good as to|be good enough to)|"
    r"do you mind|(?:may|might|could|can) i ask you to|be so good as to|"
    r"(?:i|we)(?:'d| would) be (?:very |most |so )?grateful if you (?:could|would|can)|"
    r"(?:any chance|is there any chance|do you think) (?:you (?:could|can|might)|of you)|"
    r"i (?:was|am|'m) wondering (?:if|whether) you (?:could|can|might|would)(?: possibly)?|"
    r"i wonder (?:if|whether) you (?:could|can|might|would)|"
    r"(?:i|we) (?:was|were) (?:gonna|going to|about to|meaning to) ask (?:you )?"
    r"(?:to|if you could)|"
    r"(?:i|we) (?:wanted|meant|forgot) to ask (?:you )?(?:to|if you could)|"
    r"(?:can|could) i (?:ask|get) you to|(?:can|could) i (?:trouble|bother) you to|"
    r"would it be possible (?:for you )?to|is there any way you (?:could|can)|"
    r"i (?:was|am|'m) hoping (?:that )?you (?:could|would|might|can)|"
    r"(?:i|we)(?:'d| would) (?:really )?appreciate it if you (?:could|would|can)|"
    r"it(?:'d| would) be (?:great|lovely|nice|brilliant|awesome|helpful|amazing|wonderful) if "
    r"you (?:could|would|can)|"
    r"(?:be a (?:star|love|darling|sweetheart|gem|pal|dear)|do me a favou?r)(?: and)?|"
    r"if it's not too much trouble|if it isn't too much trouble|if you don't mind|"
    r"when(?:ever)? you (?:get|have) a (?:chance|moment|minute|sec|second)|whenever you can|"
    r"if you (?:get|have) a (?:chance|moment|minute|sec|second)|if you (?:could|can|would)|"
    r"(?:are you able to|is it possible (?:for you )?to)|"
    r"(?:i|we) (?:really |just |would |'d |do )?(?:want|need|would like|'d like|like|wish|"
    r"would love|'d love|ask|am asking|'m asking) (?:you|the robot) to|"
    r"i'd like you to|i would like you to|i want you to|i need you to|"
    r"you (?:should|must|have to|need to|can|could)|"
    r"you(?:'ll| will) (?:have|need) to|you(?:'d| had) better|"
    r"(?:please )?(?:carefully|quickly|just|now|go ahead and|try to|be so kind as to)|"
    r"let's|let 's|let us|i ask you to|be so kind to|would you be a dear and|be a dear and|"
    r"what i'd (?:like you to )?do is|what i want (?:you to do )?is|what i need (?:you to do )?is|"
    r"here's what i need|the thing is|anyway|so first|first|then|next|after that|finally|"
    r"(?:second|third|fourth|fifth|last)(?=,|$)|secondly|thirdly|lastly|"
    r"step (?:one|two|three|four|five|six|seven|eight|nine|ten|\d+)(?=[,:.]|$)|"
    r"also|and)"
    r"(?:[,\s]+|$)",
    re.IGNORECASE,
)
"""How a request opens before its verb ("could you please", "I'd like you to")."""

POLITE_ENDINGS = re.compile(
    r"(?:^|(?<!\bsaid)(?<!\bsays)(?<!\bsay)(?<!\bsend)(?<!\bsends)[,\s]+)"
    r"(?:please|pls|plz|pleeease|for me please|thanks|thx|ta|ty|thank you|"
    r"thank you very much|thanks a lot|thanks so much|cheers|would you mind|if that's ok|"
    r"if that's okay|if that's alright|that would be (?:great|lovely|brilliant|amazing|awesome|"
    r"perfect|wonderful|helpful)|when you get a (?:chance|moment|minute)|if you get a chance|"
    r"when you have a (?:moment|minute|sec|second)|if you have a (?:moment|minute|sec|second)|"
    r"if you can|if you could|if possible|if you don't mind|when you can|when you have time|"
    r"(?:when|once|whenever) you(?:'re| are) (?:done|finished|free|ready)|"
    r"(?:and )?nothing else|"
    r"right now|right away|at once|asap|now|robot|ok|okay|would you|will you|could you|can you|"
    r"yeah|alright)$",
    re.IGNORECASE,
)
"""How a request ends after its last clause ("..., please", "... if you can")."""

SIGN_OFF = re.compile(
    r"(?:(?:oh,?\s+)?(?:and\s+)?(?:(?:many|much|big|huge)\s+)?"
    r"(?:thanks|thank you|thankyou|ta|cheers)"
    r"(?:\s+(?:so|very|ever so|awfully|kindly|a lot|a million|a bunch|heaps|loads|in advance|"
    r"again|muchly|much|ever so much|so very much|very much indeed))*|"
    r"(?:much|most|very) obliged|"
    r"(?:i'd|i would|i'll|i will|we'd|we would)\s+be\s+(?:ever so |very |most |so |really )?"
    r"(?:grateful|thankful|obliged)|"
    r"(?:i'd|i would|i'll|i will|we'd|we would)\s+(?:really |so |very much )?appreciate it|"
    r"(?:you're|you are) (?:a|an) (?:star|gem|lifesaver|life saver|darling|dear|treasure|angel|"
    r"legend|saint)|bless you|god bless|no rush|no hurry|there's no rush|there's no hurry)"
    r"(?:,?\s+(?:dear|dearie|love|mate|pal|robot|my dear|sweetheart|darling))?"
    r"(?:,?\s+(?:dear|dearie|love|mate|pal|robot|my dear|sweetheart|darling))?",
    re.IGNORECASE,
)
"""A sentence that only thanks the robot or softens the request ("Many thanks.", "Much
obliged.", "Thank you kindly, dear."): said to the robot, never part of a message or a thing."""

MESSAGE_OPENER = re.compile(r"^(?:(?:please|could you|can you|would you)\s+)*(?:tell|ask|remind|"
                            r"warn|inform|say|announce|let\s+\S+(?:\s+\S+)?\s+know)\b",
                            re.IGNORECASE)
"""A clause that passes a message on, whose last words may be the message's own."""
MESSAGE_ENDINGS = re.compile(r"(?:^|(?<!\bsaid)(?<!\bsays)(?<!\bsay)[,\s]+)(?:please|pls|plz|"
                             r"thanks|thx|ta|ty|thank you|cheers|would you|will you|could you|"
                             r"can you)$", re.IGNORECASE)
"""How a request to pass a message on ends: politeness only, never "now" or "okay", which
may end the message ("tell Ken the meeting is now")."""
_ONLY_HEARERS = re.compile(
    r"^(?:(?:please|could you|can you|would you)\s+)*(?:tell|say|ask|remind)(?:\s+(?:to\s+)?"
    r"(?:(?:(?-i:[A-Z])[\w'-]*|him|her|them|everyone|everybody|all|(?:the|my|our)\s+\w+)"
    r"(?:\s*,\s*|\s+and\s+)?)+)?$", re.IGNORECASE)


def message_without_ending(text: str) -> str:
    """``text``, a clause passing a message on, without its polite ending, unless that ending
    is the whole message ("tell Inaba and Inoue thank you")."""
    shorter = MESSAGE_ENDINGS.sub("", text).strip(" ,")
    return text if _ONLY_HEARERS.fullmatch(shorter) else shorter

CHATTER = re.compile(
    r"^(?:(?:good )?(?:morning|afternoon|evening)|hi|hiya|heya|hello|hey|hey there|hey robot|"
    r"yo|oi|thanks|thank you(?: so much)?|(?:i |really )?appreciate it|(?:much )?appreciated|"
    r"many thanks|thanks a (?:bunch|million)|"
    r"cheers|sorry(?: to bother you)?|excuse me(?: robot)?|listen|look|great|cool|perfect|awesome|"
    r"ugh|oh|ok|okay|hmm+|hm|um+|uh+|er+m?|ah+|well|right|quick|quickly|hurry|"
    r"roger(?: that)?|copy(?: that)?|heard|noted|understood|service|coming|yes|yep|yeah|sure|"
    r"(?:so |really |very |a bit |soo+ )?(?:tired|exhausted|knackered|shattered|starving|hungry|"
    r"thirsty|bored|sleepy|busy|swamped)|"
    r"you're (?:a|the) \w+|you are (?:a|the) \w+|that's (?:all|it)|be a dear|"
    r"(?:you're|you are) (?:done|finished|free)(?: for (?:the day|today|now|tonight))?|"
    r"(?:i'm|im|i am) (?:so |really |literally |about to be )?(?:dying|starving|parched|"
    r"famished|freezing|boiling|knackered|wiped|exhausted|shattered|sick|ill|poorly|late|"
    r"stuck|swamped|in a rush|in a hurry)(?: of (?:thirst|hunger))?|"
    r"no rush|no hurry|take your time|(?:anything|any one|whatever|either)(?:'s| is) fine|"
    r"it doesn't matter which|(?:(?:can|could|would) you )?do (?:that|it|this)(?: for me)?|"
    r"thank you for (?:having|helping|\w+ing) (?:me|us)|"
    r"(?:finally |just )?(?:sat|got|came|back|home) (?:down|home|back|in|from \S+(?: \S+)?)|"
    r"(?:long|busy|tough|hard|big) (?:day|week|night|morning)|"
    r"(?:honestly |oh |god |gosh |man |boy )?what an? (?:\w+ )?\w+|"
    r"so (?:that )?(?:it|they|he|she|i|we|you) .+)$"
    r"|^(?:i|he|she|they|we|it|there(?! is| are|'s| was| were)|that|this|someone|somebody|"
    r"everyone|nobody|"
    r"the (?:\w+ )?\w+(?= (?:is|are|was|were|has|have|had|will)\b)|"
    r"(?-i:[A-Z])[\w-]+(?='s (?:been|got|gone|run|hungry|thirsty|tired|busy|home|here|back|"
    r"coming|working|feeling|not|always|just|still|on|in|at)\b)|"
    r"(?-i:[A-Z])[\w-]+(?= (?:always|never|usually|often|just|asked|said|told|wants|needs|is|"
    r"was|has|had|called|texted|"
    r"likes|loves|hates)\b))"
    r"(?:'s|'re|'ve|'m|'d|'ll| is| are| was| were| has| have| had| am| think| know| guess| hope| "
    r"believe| feel| left| put| asked| forgot| said| told| want| wants| needs| likes| loves| "
    r"keeps| kept| keep| wondered| wonders| was wondering| mentioned| reckons| "
    r"usually| always| never| just| only| might| may| must| will| won't| can't| couldn't| "
    r"should| shouldn't| did| didn't| do| don't| does| doesn't)\b(?!.*\b(?:you to|for me)\b)",
    re.IGNORECASE,
)
"""What people say around a request that asks for nothing: greetings, thanks, and statements
about themselves or others ("I know you just came off the charger", "he's at his desk")."""

NEGATION = re.compile(
    r"^(?:(?:please )?(?:do not|don't|dont|never|no need to|you don't need to|"
    r"you do not need to|there's no need to|there is no need to|stop(?!\s+(?:by|off|in at)\b)|"
    r"avoid|skip|forget(?: about)?(?=\s+(?:the|my|your|his|her|our)\s)|scratch(?=\s+the\s)|"
    r"you needn't|needn't))\b\s*",
    re.IGNORECASE,
)
"""A clause the person asks the robot not to do ("don't go to the kitchen")."""

OWN_ROOM = (r"(?P<who>(?-i:[A-Z])[\w-]+)(?:'s|\u2019s)\s+"
            r"(?:room|bedroom|study|office|desk|place|seat)")
"""Someone's own room or desk ("Ken's room"): a thing brought there is brought to them."""

STATES = r"off|on|open|closed|shut|locked|unlocked|empty|full"
"""How a thing looked at may be found ("check the light is off"), a regex alternation: what a
look is for, said after the thing or the place, in the planner's reading and its handlers."""

TAKE_BACK_WORDS = (r"never ?mind|forget (?:it|that|about (?:it|that))|scratch that|cancel that|"
                   r"(?:(?:no|actually|on second thoughts?),?\s+)?(?:don't|do not|dont)"
                   r"(?:\s+(?:bother|worry(?: about (?:it|that))?|do (?:it|that)))?"
                   r"(?=\s*(?:[,.!;]|$))|"
                   r"(?:(?:there's|there is)\s+)?no need(?: for (?:it|that|one|them))?"
                   r"(?: (?:any ?more|after all))?(?=\s*(?:[,.!;]|$))|"
                   r"(?:actually,?\s+)?(?:i|we) (?:don't|do not) need (?:it|that|them|one)"
                   r"(?: (?:any ?more|after all))?(?=\s*(?:[,.!;]|$))")
"""Words that take back what was just said, for ``CANCEL`` and a sentence that takes back the
one before."""

CANCEL = re.compile(rf"^(?:(?:actually|oh|um+|hmm+|ah|well|sorry|no),?\s+)*(?:{TAKE_BACK_WORDS}|"
                    r"no,? wait|wait,? no|no no)\b[\s,]*", re.IGNORECASE)
"""Words that take back what was just said ("never mind", "scratch that")."""

CORRECTION = re.compile(
    r"^(?:(?:oh|ah|um+|uh+|er+|hmm+),?\s+)?"
    r"(?:actually|no(?=\s*(?:[,.!;]|$|(?:i mean|i meant|actually|sorry|wait|make|the|a|an|my|"
    r"to|in|at|on|from|not)\b))|oops|sorry(?=\s*,)|i mean|i meant|rather|or rather|"
    r"make (?:it|that)|change (?:it|that) to|on second thought|on second thoughts|"
    r"wait(?=\s*,))\b[\s,]*",
    re.IGNORECASE,
)
"""Words that open a correction of what came before ("actually, ...", "I mean ...", "oh wait,
...", "no, not that, ..."), after a sound the person makes first ("oh", "um")."""

INSTEAD = re.compile(r"[\s,]*\b(?:instead(?: of (?:that|it|this))?|rather)\b[\s,]*$",
                     re.IGNORECASE)
"""A clause that replaces an earlier one ("... instead")."""

_SOMEONE_OR_IT = (r"(?:it|they|there|he|she|someone|somebody|people|guests|visitors|"
                  r"(?:the|my|our|your|his|her|their)\s+\w+|(?-i:[A-Z])[a-z][\w-]*)")
CONDITION = re.compile(
    r"\b(?:if|unless|only if|only when|in case|as long as|provided(?: that)?|whenever|"
    rf"when(?:ever)? {_SOMEONE_OR_IT}(?:'s|'re| \w+)|until|"
    # "when you're done at the Subway": after something this errand does not say
    r"(?:when|once|after) you(?:'re|'ve| are| have)? (?:done|finished|through)|"
    rf"(?:once|as soon as|after|by the time) {_SOMEONE_OR_IT}(?:'s|'re| is| are| has| have|"
    r" gets?| comes?| wakes?| arrives?| finish(?:es)?| leaves?| returns?| \w+s)|"
    r"as soon as (?:i|we)\b)\b",
    re.IGNORECASE,
)
"""Words that make a clause a condition the robot cannot check ("unless the door is closed")."""

EMBEDDED_QUESTION = re.compile(
    r"\b(?:(?:check|see|look|ask|find out|tell me|know|wonder|asking)|"
    r"(?:ask|asking|check with)\s+(?:\S+\s+){1,2}?(?:and\s+(?:\S+\s+){1,2}?)?)\s*"
    r"(?:whether|if)\b|"
    r"\b(?:ask|asking)\s+(?:the\s+\w+|(?-i:[A-Z])[\w-]*(?:\s+(?-i:[A-Z])[\w-]*)?)\s+(?:at|in|by|"
    r"on|near|outside)\s+(?:\S+\s+){1,3}?(?:whether|if)\b|"
    r"\b(?:ask|asking)\s+(?:\S+\s+){1,2}?when\b",
    re.IGNORECASE,
)
"""An "if" that asks, not one that sets a condition ("check if the door is open", "ask Mum if
she wants tea")."""

UNCOVERED_VERBS = frozenset(
    "wash clean cook bake boil fry heat microwave warm cool chill freeze melt cut chop slice peel "
    "stir mix pour fill refill empty brew make prepare feed water plant grow mop sweep "
    "vacuum hoover dust wipe scrub polish tidy fold iron dry hang sew knit fix repair build "
    "assemble install paint draw write type print scan copy fax email text call phone ring dial "
    "book reserve charge plug unplug switch turn dim brighten lock unlock knock push press "
    "flush sit stand lie sleep rest wait stay remain dance sing play watch read study learn teach "
    "drive ride fly swim climb jump kick shoot listen record film photograph photocopy sell "
    "rent lend borrow sign organise organize sort arrange stack recycle wake remind shower bathe "
    "dress undress comb brush shave massage hug kiss tickle tie untie wrap unwrap pack unpack "
    "load unload rinse soak scrub start stop run restart reboot reset repair refill feed bathe "
    "mend cover uncover replace install uninstall update download upload send post mail ship "
    "translate measure weigh check-in deliver-mail take-a-photo photograph snap entertain "
    "babysit walk-the-dog help keep".split()
)
"""Common verbs of errands and housework that no built-in skill does: a clause opening with one
is named in the plan's ``not_done`` ("'wash it': the robot has no skill to wash") instead of
being dropped. A verb the parser reads as a skill ("throw it away", "watch the door") is read as
that skill first; entries with a hyphen never open a clause and only say what the set is for."""


FUNCTION_WORDS = frozenset(
    "and or but then also too as well so now first next finally after before afterwards later "
    "please kindly just again back here there right away quickly slowly carefully gently urgently "
    "immediately soon still really very much thanks thank ok okay hey hi hello sorry um uh "
    "is are was were be been being am do does did done have has had will would can could shall "
    "should may might must need needs want wants like i'd i'm i'll you'd you're you'll it's "
    "that's there's what's let's don't can't won't what which who whom whose where when how "
    "why whether if all both each every either neither not no yes one ones thing things same "
    "something anything nothing everything stuff bit lot way time minute moment while "
    "straight directly off up down out over away around through across along into onto "
    "upstairs downstairs inside outside nearby fast quick robot s instead rather actually "
    "wait mean meant oops he's she's they're we're he'd she'd they'd we'd he'll she'll they'll "
    "we'll i've you've we've they've isn't aren't wasn't weren't doesn't didn't "
    "waiting standing sitting "
    "left right far near end side corner middle center centre front top bottom edge".split()
)
"""Words that name nothing a plan acts on (and the parts of a place, "the far end of the
table", that a robot's map does not resolve): a plan need not mention them."""


KINDS: dict[str, frozenset[str]] = {
    kind: frozenset(members.split())
    for kind, members in {
        "drink": "drink drinks beverage water juice milk tea coffee cola soda lemonade beer lager "
                 "wine sake latte espresso canned bottled",
        "snack": "snack snacks crisps chips cookie cookies biscuit biscuits crackers nuts "
                 "peanuts chocolate candy sweets bar granola popcorn",
        "medicine": "medicine medicines pills painkillers plasters bandage paracetamol",
        "food": "food lunch dinner breakfast meal sandwich sandwiches sub roll wrap salad "
                "bread chicken beef egg soup noodles rice muffin cake pastry",
    }.items()
}
"""Words that say what kind a thing is, for an errand that names a kind (``@drink@``) but not
where it is: the store whose items are of that kind is where to look."""


def kind_of(name: str) -> frozenset[str] | None:
    """The words of the kind a variable or a word names ("@drink@", "a snack"), or None."""
    for word in words(name.replace("_", " ").replace("-", " ").strip("@")):
        word = word.strip("@")
        for kind, members in KINDS.items():
            if word in (kind, kind + "s") or word in members:
                return members
    return None


def words(text: str) -> list[str]:
    """Lower-case words of ``text`` (variables kept whole, apostrophes inside words kept)."""
    return re.findall(r"@[a-z0-9_-]+@|[a-z0-9]+(?:['\u2019][a-z]+)?", text.lower())


def initials(text: str) -> str:
    """The first letters of ``text``'s words but its determiners ("the Orange Juice" -> "oj"),
    for a thing said by its initials."""
    return "".join(w[0] for w in words(text) if w not in DETERMINERS)


def names_person(text: str) -> bool:
    """Whether ``text`` describes a person by a noun or a description ("my mother", "the waiter",
    "the man wearing a red shirt"); a bare name is judged by the caller, who knows the places."""
    said = words(re.split(r"\s+(?:who|that|which)\s+", text, maxsplit=1)[0])
    if set(said) & PERSON_DESCRIPTIONS:
        return True
    # the head noun decides: "the guest" is a person, "the guest towel" a towel
    for i, word in enumerate(said):
        if i and word in _COMPLEMENT:
            break  # "a drink for everyone", "a juice for the courier": the drink is the head
        if word in PERSON_NOUNS:
            rest = said[i + 1:]
            if not rest or rest[0] in _AFTER_HEAD or rest[0] in _POSTURES or (
                    rest[0].endswith("ing") and len(rest) > 1):
                return True  # "the visitor waiting at the door"
    return False


_COMPLEMENT = frozenset({"for", "of", "from", "with", "to", "in", "at", "on", "by", "near",
                        "behind", "beside", "outside", "inside"})
"""Words after which a person noun no longer heads the phrase ("a drink for everyone")."""
_AFTER_HEAD = frozenset({"in", "at", "on", "by", "near", "from", "with", "of", "next", "behind",
                         "beside", "outside", "inside", "over", "who", "that", "there", "here",
                         "and", "or", "to", "for", "'s"})
"""Words that may follow a person noun that is the head of its phrase ("the man in red")."""
_POSTURES = frozenset({"waiting", "standing", "sitting", "lying", "wearing", "holding",
                       "carrying", "sleeping", "talking", "working", "reading", "queuing",
                       "queueing", "walking", "dressed"})
"""Participles after a person noun that describe the person ("the visitor waiting")."""


def person_key(text: str) -> str:
    """How a person is looked up by name: lower-case words without titles and without the
    determiners before them ("Professor Inaba" -> "inaba", "the barista" -> "barista")."""
    said = [w for w in words(text) if w not in TITLES]
    while said and said[0] in DETERMINERS:
        said = said[1:]
    return " ".join(said)


def may_be(pronoun: str, name: str) -> bool:
    """Whether ``pronoun`` (he, him, she, her) may stand for ``name`` ("her" for Mum, not for
    Dad; for a name the lexicon cannot tell, yes)."""
    said = set(words(name))
    if pronoun.lower() in {"he", "him", "his"}:
        return not said & FEMALE
    if pronoun.lower() in {"she", "her", "hers"}:
        return not said & MALE
    return True


def third_person(verb: str) -> str:
    """The third-person singular of a verb ("wash" -> "washes", "carry" -> "carries")."""
    if verb.endswith(("s", "sh", "ch", "x", "z", "o")):
        return verb + "es"
    if len(verb) > 2 and verb.endswith("y") and verb[-2] not in "aeiou":
        return verb[:-1] + "ies"
    return verb + "s"


PAST_BASE: dict[str, str] = {
    "went": "go", "came": "come", "took": "take", "ate": "eat", "saw": "see", "gave": "give",
    "got": "get", "made": "make", "said": "say", "put": "put", "left": "leave", "found": "find",
    "bought": "buy", "brought": "bring", "thought": "think", "told": "tell", "wrote": "write",
    "ran": "run", "began": "begin", "kept": "keep", "lost": "lose", "sent": "send", "met": "meet",
    "paid": "pay", "broke": "break", "hid": "hide"}
"""Irregular past forms and their base ("how the experiment went": "How did it go?"), so that
a question asked with "did" still says every word of the errand."""
