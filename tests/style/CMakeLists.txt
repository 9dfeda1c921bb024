# Machine checks of the code's shape (docs/architecture.md, "Layering").
add_test(NAME format_check COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/format_check.sh ${CMAKE_SOURCE_DIR})
# Every message, enum, field and enum value in idl/proto/*.proto has a comment.
add_test(NAME proto_docs_check COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/proto_docs_check.py ${CMAKE_SOURCE_DIR})
# Every header under idl/, envsim/, replay/, learner/, actors/ and deploy/ opens with a
# // comment of at least one full sentence.
add_test(NAME header_docs_check COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/header_docs_check.py ${CMAKE_SOURCE_DIR})
add_test(NAME layering_check COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/layering_check.py ${CMAKE_SOURCE_DIR})
