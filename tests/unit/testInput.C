// Bad input gives a clear error that names the entry or lists the choices

#include "TestHelpers.H"

using namespace testing_chain;

TEST(Input, UnknownContactModelListsValidTypes)
{
    try
    {
        ContactModel::New("hertz", ContactParameters());
        FAIL() << "no error";
    }
    catch (const InputError& e)
    {
        const std::string m = e.what();
        EXPECT_NE(m.find("hertz"), std::string::npos);
        for (const auto& t : ContactModel::types()) EXPECT_NE(m.find(t), std::string::npos);
    }
}

TEST(Input, OutOfRangeEntriesAreNamed)
{
    auto message = [](ContactParameters p)
    {
        try { p.check(); } catch (const InputError& e) { return std::string(e.what()); }
        return std::string();
    };
    ContactParameters p;
    p.restitution = 1.2;
    EXPECT_NE(message(p).find("restitution"), std::string::npos);
    p = ContactParameters(); p.restitution = -0.1;
    EXPECT_NE(message(p).find("restitution"), std::string::npos);
    p = ContactParameters(); p.friction = -0.1;
    EXPECT_NE(message(p).find("friction"), std::string::npos);
    p = ContactParameters(); p.stiffness = -1;
    EXPECT_NE(message(p).find("stiffness"), std::string::npos);

    EXPECT_THROW(Chain::uniform(Dimension::two, 0, rod()), InputError);
    SegmentProperties s = rod();
    s.length = 0;
    EXPECT_THROW(s.check(), InputError);
    s = rod(); s.diameter = -1;
    EXPECT_THROW(s.check(), InputError);

    Chain c = Chain::uniform(Dimension::two, 3, rod());
    c.setAllJoints({-1, 0});
    ChainSystem sys(params2D());
    EXPECT_THROW(sys.addChain(c), InputError);
}
